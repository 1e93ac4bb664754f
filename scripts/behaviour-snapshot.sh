#!/usr/bin/env bash
# Every behaviour output of stepwise in one folder, for checking that a
# change that should not change behaviour does not (issue 29):
#
#   scripts/behaviour-snapshot.sh OUT     # at the commit before the change
#   scripts/behaviour-snapshot.sh OUT2    # after it
#   scripts/behaviour-compare.sh OUT OUT2 # every file the same, or which differ
#
# It builds the release `stepwise` program and the composer's `heldout`
# example, then writes: every examples/*.json composed (BVH, report,
# printout), `stepwise demo` (BVH, report, page, plots), db-info, patterns
# and graphs with their plots, classify (text and JSON), view, cleanup with a
# report, export (GLB and glTF), inspect, convert, footprints, and the held-out table with and without cleanup with every
# held-out composition dumped. Each JSON, printout and page also gets a
# `.stripped` copy without timings and without OUT's own path; compare
# those, the BVH files and the plots. Needs the shared captures (as the
# default data: ../shared/mocap, or $STEPWISE_MOCAP).
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: $0 OUT_DIR" >&2; exit 2; }
cd "$(dirname "$0")/.."
OUT=$(realpath -m "$1")
# STEPWISE_BIN and HELDOUT_BIN run other builds (e.g. of an older commit).
BIN=${STEPWISE_BIN:-target/release/stepwise}
HELD=${HELDOUT_BIN:-target/release/examples/heldout}
[ -n "${STEPWISE_BIN:-}" ] || cargo build --release --quiet -p stepwise --bin stepwise
[ -n "${HELDOUT_BIN:-}" ] || cargo build --release --quiet -p composer --example heldout
rm -rf "$OUT"; mkdir -p "$OUT"/examples "$OUT"/dump "$OUT"/demo "$OUT"/extra
for f in examples/*.json; do
    n=$(basename "$f" .json)
    "$BIN" compose "$f" --out "$OUT/examples/$n.bvh" --report "$OUT/examples/$n.report.json" \
        > "$OUT/examples/$n.stdout" 2>&1 || echo "exit $?" >> "$OUT/examples/$n.stdout"
done
"$BIN" demo --out-dir "$OUT/demo" > "$OUT/demo/stdout" 2>&1
DB=out/cache/cmu-deepmimic.stepdb
MOCAP=${STEPWISE_MOCAP:-../shared/mocap}
"$BIN" db-info "$DB" > "$OUT/extra/db-info.stdout" 2>&1 || true
"$BIN" patterns "$DB" --plot "$OUT/extra/patterns" > "$OUT/extra/patterns.stdout" 2>&1 || true
"$BIN" graphs "$DB" --plot "$OUT/extra/graphs" > "$OUT/extra/graphs.stdout" 2>&1 || true
"$BIN" classify examples/mixed.json --db "$DB" --json > "$OUT/extra/classify.json" 2>&1 || true
"$BIN" classify examples/leap.json --db "$DB" > "$OUT/extra/classify.stdout" 2>&1 || true
"$BIN" view "$OUT/demo/demo.bvh" --report "$OUT/demo/demo.report.json" --out "$OUT/extra/view.html" \
    > "$OUT/extra/view.stdout" 2>&1 || true
"$BIN" cleanup "$MOCAP/cmu-deepmimic/02_02.bvh" --out "$OUT/extra/cleanup.bvh" \
    --report "$OUT/extra/cleanup.json" > "$OUT/extra/cleanup.stdout" 2>&1 || true
"$BIN" export "$OUT/demo/demo.bvh" --out "$OUT/extra/demo.glb" > "$OUT/extra/export.stdout" 2>&1 || true
"$BIN" export "$OUT/demo/demo.bvh" --out "$OUT/extra/demo.gltf" >> "$OUT/extra/export.stdout" 2>&1 || true
"$BIN" inspect "$MOCAP/bandai-namco/dataset-2_walk_normal_001.bvh" --json > "$OUT/extra/inspect.json" 2>&1 || true
"$BIN" convert "$MOCAP/cmu-hahne/01_01.bvh" --out "$OUT/extra/convert.bvh" --fps 30 --metres > "$OUT/extra/convert.stdout" 2>&1 || true
"$BIN" footprints "$MOCAP/cmu-deepmimic/127_04.bvh" --out "$OUT/extra/footprints.json" > "$OUT/extra/footprints.stdout" 2>&1 || true
HELDOUT_DUMP="$OUT/dump" "$HELD" > "$OUT/heldout.txt" 2> "$OUT/heldout.err"
"$HELD" --no-cleanup > "$OUT/heldout-nocleanup.txt" 2>> "$OUT/heldout.err"
python3 - "$OUT" <<'PY'
import json, os, re, sys
out = sys.argv[1]
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if "timing" not in k}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
for dp, _, fs in os.walk(out):
    for f in fs:
        p = os.path.join(dp, f)
        if f.endswith(".json"):
            try:
                d = json.load(open(p))
            except ValueError:
                continue
            text = json.dumps(strip(d), indent=1, sort_keys=True)
        elif f.endswith(("stdout", ".txt", ".html", ".err", ".gltf")):
            text = open(p, errors="replace").read()
            text = re.sub(r"timings \(ms\):.*", "timings (ms): <T>", text)
            text = re.sub(r"\d+(\.\d+)? ?(ms|s)\b", "<T>", text)
        else:
            continue
        open(p + ".stripped", "w").write(text.replace(out, "<OUT>"))
PY
echo "wrote $OUT"

#!/usr/bin/env python3
"""Writes docs/bad-input.md: every class of bad input we try, fed to the real
`stepwise` program, with the exact error it prints.

Usage: python3 scripts/bad-input.py [--check]
  (builds target/debug/stepwise with cargo first; needs the cmu-deepmimic
  database, built into out/cache/ by `stepwise demo` or on first use here)
--check fails if docs/bad-input.md differs from what the program prints now.
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs/bad-input.md"

BVH_HEAD = """HIERARCHY
ROOT Hips
{
 OFFSET 0 0 0
 CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
 JOINT Leg
 {
  OFFSET 0 -1 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  End Site
  {
   OFFSET 0 -1 0
  }
 }
}
"""
GOOD_BVH = BVH_HEAD + "MOTION\nFrames: 2\nFrame Time: 0.033333\n0 1 0 0 0 0 10 0 0\n0 1 0.1 0 0 0 12 0 0\n"


def deep(n):
    s = "HIERARCHY\nROOT J0\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
    for i in range(1, n):
        s += f"JOINT J{i}\n{{\n OFFSET 0 1 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
    s += "End Site\n{\n OFFSET 0 1 0\n}\n" + "}\n" * n
    return s + "MOTION\nFrames: 1\nFrame Time: 0.0333\n" + " ".join(["0"] * (3 * n)) + "\n"


def fp(foot, x, z, y=0.0, h=0.0, **kw):
    d = {"foot": foot, "position": [x, y, z], "heading_deg": h}
    d.update(kw)
    return d


def fps(*f):
    return json.dumps({"footprints": list(f)})


WALK = [fp("left", 0.1, 0.0), fp("right", -0.1, 0.0), fp("left", 0.1, 0.6), fp("right", -0.1, 1.2)]

# (section, what, file name, content, command with {f} for the file)
CASES = [
    ("BVH", "truncated inside the hierarchy", "truncated.bvh", BVH_HEAD[:120], "inspect {f}"),
    ("BVH", "truncated inside the motion (fewer values than frames × channels)", "short-motion.bvh", GOOD_BVH[:-20], "inspect {f}"),
    ("BVH", "wrong channel count (`CHANNELS 7`)", "channels7.bvh", GOOD_BVH.replace("CHANNELS 6", "CHANNELS 7"), "inspect {f}"),
    ("BVH", "channel count that does not match the names (`CHANNELS 4` + 3 names)", "channels4.bvh", GOOD_BVH.replace("CHANNELS 3", "CHANNELS 4"), "inspect {f}"),
    ("BVH", "unknown channel name", "channel-name.bvh", GOOD_BVH.replace("Zrotation Xrotation Yrotation\n  End", "Zrotation Xrotation Wrotation\n  End"), "inspect {f}"),
    ("BVH", "NaN in the motion", "nan.bvh", GOOD_BVH.replace("0 1 0.1", "0 NaN 0.1"), "inspect {f}"),
    ("BVH", "infinite value in the motion", "inf.bvh", GOOD_BVH.replace("0 1 0.1", "0 1e999 0.1"), "inspect {f}"),
    ("BVH", "NaN offset", "nan-offset.bvh", GOOD_BVH.replace("OFFSET 0 -1 0\n  CHANNELS", "OFFSET 0 nan 0\n  CHANNELS"), "inspect {f}"),
    ("BVH", "huge frame count (`Frames: 4000000000`)", "huge-frames.bvh", GOOD_BVH.replace("Frames: 2", "Frames: 4000000000"), "inspect {f}"),
    ("BVH", "frame count larger than the data (`Frames: 5`, 2 given)", "more-frames.bvh", GOOD_BVH.replace("Frames: 2", "Frames: 5"), "inspect {f}"),
    ("BVH", "negative frame count", "neg-frames.bvh", GOOD_BVH.replace("Frames: 2", "Frames: -2"), "inspect {f}"),
    ("BVH", "zero or negative frame time", "frame-time.bvh", GOOD_BVH.replace("0.033333", "0"), "inspect {f}"),
    ("BVH", "deep nesting (300 joints in a chain)", "deep.bvh", deep(300), "inspect {f}"),
    ("BVH", "unbalanced braces", "braces.bvh", GOOD_BVH.replace("}\nMOTION", "MOTION"), "inspect {f}"),
    ("BVH", "non-UTF-8 bytes in a joint name (a warning, the file is read)", "latin1.bvh", GOOD_BVH.replace("Leg", "B\xe9in").encode("latin-1"), "inspect {f}"),
    ("BVH", "non-UTF-8 bytes in a number", "latin1-number.bvh", GOOD_BVH.replace("0 1 0.1", "0 1\xe9 0.1").encode("latin-1"), "inspect {f}"),
    ("BVH", "random bytes", "random.bvh", bytes(range(256)) * 4, "inspect {f}"),
    ("BVH", "empty file", "empty.bvh", b"", "inspect {f}"),
    ("footprints", "not JSON", "syntax.json", '{"footprints": [', "compose {f} --db {db} --out {out}"),
    ("footprints", "NaN (JSON has no NaN: `NaN` is a syntax error)", "nan.json", fps(*WALK).replace("0.6", "NaN", 1), "compose {f} --db {db} --out {out}"),
    ("footprints", "NaN in RON", "nan.ron", "(footprints: [(foot: left, position: (0.1, 0.0, 0.0), heading_deg: 0.0), (foot: right, position: (NaN, 0.0, 0.0), heading_deg: 0.0)])", "compose {f} --db {db} --out {out}"),
    ("footprints", "number too large for f64 (`1e999`)", "inf.json", fps(*WALK).replace("0.6", "1e999", 1), "compose {f} --db {db} --out {out}"),
    ("footprints", "unknown field", "unknown.json", fps(WALK[0], dict(WALK[1], colour="red"), *WALK[2:]), "compose {f} --db {db} --out {out}"),
    ("footprints", "missing field", "missing.json", json.dumps({"footprints": [{"foot": "left", "position": [0, 0, 0]}]}), "compose {f} --db {db} --out {out}"),
    ("footprints", "unknown foot", "foot.json", fps(WALK[0], dict(WALK[1], foot="middle")), "compose {f} --db {db} --out {out}"),
    ("footprints", "+10 km coordinate", "far.json", fps(*WALK[:3], fp("right", -0.1, 10000.5)), "compose {f} --db {db} --out {out}"),
    ("footprints", "−10 km coordinate", "far-neg.json", fps(*WALK[:3], fp("right", -10000.5, 1.2)), "compose {f} --db {db} --out {out}"),
    ("footprints", "time going backwards", "time.json", fps(dict(WALK[0], time=1.0), dict(WALK[1], time=0.5)), "compose {f} --db {db} --out {out}"),
    ("footprints", "negative time", "neg-time.json", fps(dict(WALK[0], time=-1.0), WALK[1]), "compose {f} --db {db} --out {out}"),
    ("footprints", "too many footprints (100,001)", "many.json", fps(*([fp("left", 0.1, 0.0), fp("right", -0.1, 0.0)] * 50001)[:100001]), "compose {f} --db {db} --out {out}"),
    ("footprints", "two feet in the same place", "same-place.json", fps(WALK[0], WALK[1], fp("left", 0.1, 0.6), fp("right", 0.1, 0.6)), "compose {f} --db {db} --out {out}"),
    ("footprints", "wrong file extension", "walk.txt", fps(*WALK), "compose {f} --db {db} --out {out}"),
    ("footprints", "file that does not exist", "missing-file.json", None, "compose {f} --db {db} --out {out}"),
    ("database", "wrong magic (not a database)", "wrong-magic.stepdb", b"NOTADB\0\0" + b"\0" * 32, "db-info {f}"),
    ("database", "bundle of another format version", "version.stepdb", b"STEPWBN\0" + struct.pack("<I", 99) + b"\0" * 32, "db-info {f}"),
    ("database", "step database of another format version", "steps-version.stepdb", b"STEPWDB\0" + struct.pack("<I", 1) + b"\0" * 32, "db-info {f}"),
    ("database", "RON bundle of another format version", "version.ron", '(kind: "stepwise database", format_version: 7)', "db-info {f}"),
    ("database", "header only, truncated inside the version", "header.stepdb", b"STEPWBN\0\1\0", "db-info {f}"),
    ("database", "truncated (the first 4 kB of a real database)", "truncated.stepdb", "REAL[:4096]", "db-info {f}"),
    ("database", "a real database with bytes appended", "tail.stepdb", "REAL+", "db-info {f}"),
    ("database", "random bytes", "random.stepdb", bytes((i * 7919 + 13) % 256 for i in range(4096)), "db-info {f}"),
    ("database", "RON that is not a database", "other.ron", "(x: 1)", "db-info {f}"),
    ("database", "empty file", "empty.stepdb", b"", "db-info {f}"),
    ("composition", "empty footprint list", "empty.json", fps(), "compose {f} --db {db} --out {out}"),
    ("composition", "one footprint", "one.json", fps(WALK[0]), "compose {f} --db {db} --out {out}"),
    ("composition", "first two footprints of the same foot", "same-foot.json", fps(WALK[0], fp("left", 0.1, 0.6), fp("right", -0.1, 1.2)), "compose {f} --db {db} --out {out}"),
    ("composition", "unreachable step, `--strict` (a 5 m stride)", "unreachable.json", fps(*WALK, fp("left", 0.1, 6.2)), "compose {f} --db {db} --out {out} --strict"),
    ("composition", "unreachable height, `--strict` (a 2 m rise)", "rise.json", fps(*WALK, fp("left", 0.1, 1.8, y=2.0)), "compose {f} --db {db} --out {out} --strict"),
    ("composition", "correction that needs more than 1000 inserted footprints (a 2 km stride)", "gap.json", fps(*WALK, fp("left", 0.1, 2000.0)), "compose {f} --db {db} --out {out}"),
]


def main():
    check = "--check" in sys.argv
    subprocess.run(["cargo", "build", "--quiet", "-p", "stepwise", "--bin", "stepwise"], cwd=ROOT, check=True)
    exe = ROOT / "target/debug/stepwise"
    db = ROOT / "out/cache/cmu-deepmimic.stepdb"
    # A missing cache, or one an older stepwise wrote (another format
    # version), is rebuilt: the cases need a database this binary reads.
    if not db.is_file() or subprocess.run([exe, "db-info", db], cwd=ROOT, capture_output=True).returncode != 0:
        subprocess.run([exe, "build-db", "--out", db], cwd=ROOT, check=True, capture_output=True)
    real = db.read_bytes()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "bad").mkdir()
        for section, what, name, content, cmd in CASES:
            if content == "REAL[:4096]":
                content = real[:4096]
            elif content == "REAL+":
                content = real + b"\0\0\0"
            f = f"bad/{name}"
            if content is not None:
                (tmp / f).write_bytes(content if isinstance(content, bytes) else content.encode())
            args = cmd.format(f=f, db="db.stepdb", out="bad/out.bvh").split()
            os.symlink(db, tmp / "db.stepdb") if not (tmp / "db.stepdb").exists() else None
            r = subprocess.run([exe, *args], cwd=tmp, capture_output=True, timeout=600)
            out = r.stderr.decode(errors="replace").strip()
            if r.returncode == 0:
                warn = [l for l in (r.stdout.decode(errors="replace") + "\n" + out).splitlines() if "warning" in l.lower()]
                out = "(accepted) " + (warn[0].strip() if warn else "no error")
            if r.returncode not in (0, 1) or "panicked" in out:
                print(f"{name}: exit {r.returncode}: {out}", file=sys.stderr)
                sys.exit(1)
            if (tmp / "bad/out.bvh").exists():
                print(f"{name}: an output was written", file=sys.stderr)
                sys.exit(1)
            out = out.replace("|", "\\|").replace("\n", " ")
            out = "".join(c if c >= " " else f"\\x{ord(c):02x}" for c in out)
            rows.append(f"| {section} | {what} | `stepwise {' '.join(args)}` | `` {out} `` |")
    text = HEADER + "\n".join(rows) + "\n" + FOOTER
    if check:
        if DOC.read_text() != text:
            print("docs/bad-input.md is out of date: run python3 scripts/bad-input.py", file=sys.stderr)
            sys.exit(1)
        return
    DOC.parent.mkdir(exist_ok=True)
    DOC.write_text(text)
    print(f"wrote {DOC.relative_to(ROOT)} ({len(rows)} cases)")


HEADER = """# Bad input and what a user sees

Every class of bad input we try, given to the real `stepwise` program, with
the exact message it prints on standard error (after `error: `, exit code 1)
— or `(accepted)` where the input is read with a warning. No case panics and
no case writes an output file. The table is generated by
`python3 scripts/bad-input.py` (which builds `target/debug/stepwise` and runs
it on each file from a temporary folder, so paths are `bad/…`); do not edit it
by hand. `db.stepdb` is the `cmu-deepmimic` database.

The fuzz targets in `fuzz/` (see `fuzz/README.md`) feed the same readers
arbitrary bytes: the BVH reader, the footprint reader (JSON and RON, then
correction), the database loader (binary and RON, bundles and bare step
databases) and composition on the real database.

| input | bad input | command | message |
|---|---|---|---|
"""

FOOTER = """
## Limits

| limit | default | where | configurable by |
|---|---|---|---|
| BVH file size | 2 GiB | `mocap_io::bvh::Limits::max_bytes` | `bvh::read_file_with` / `read_bytes_with` |
| BVH joints | 1024 | `Limits::max_joints` | same |
| BVH frames | 10,000,000 | `Limits::max_frames` | same |
| BVH nesting depth | 256 | `Limits::max_depth` | same |
| footprint file size | 64 MiB | `step_db::footprint::Limits::max_bytes` | `FootprintFile::read_with` / `parse_with` |
| footprints per file | 100,000 | `step_db::footprint::Limits::max_footprints` | same |
| footprint coordinates | ±10 km | `step_db::footprint::MAX_COORDINATE_M` | constant |
| footprints inserted by correction | 1000 | `patterns::correct::MAX_INSERTED` | constant |
"""

if __name__ == "__main__":
    main()

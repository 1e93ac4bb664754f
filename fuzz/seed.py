#!/usr/bin/env python3
"""Fills fuzz/corpus/<target>/ with seeds, at run time (nothing here is
committed): a few BVH files of ../shared/mocap (one per skeleton set, cut to
their hierarchy and 5 frames so runs stay fast), the footprint files of
examples/ (JSON and RON), and database headers plus the first bytes of a real
database when out/cache/ holds one.

Usage: python3 fuzz/seed.py [MOCAP_DIR]
"""
import json
import os
import re
import struct
import sys
from pathlib import Path

FUZZ = Path(__file__).resolve().parent
ROOT = FUZZ.parent
MOCAP = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("STEPWISE_MOCAP", ROOT.parent / "shared/mocap"))
CORPUS = FUZZ / "corpus"


def put(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def short_bvh(text, frames=5):
    """The hierarchy and the first `frames` frames, with `Frames:` fixed."""
    head, sep, motion = text.partition("MOTION")
    if not sep:
        return text
    lines = motion.strip().splitlines()
    out = [l for l in lines[:2]]
    out = [re.sub(r"(?i)frames:\s*\d+", f"Frames: {frames}", l) for l in out]
    return head + "MOTION\n" + "\n".join(out + lines[2 : 2 + frames]) + "\n"


# BVH: one clip per set, cut short; and the smallest whole file.
if MOCAP.is_dir():
    for set_dir in sorted(p for p in MOCAP.iterdir() if p.is_dir()):
        bvhs = sorted(set_dir.glob("*.bvh"), key=lambda p: p.stat().st_size)
        for p in bvhs[:2]:
            put("bvh_reader", f"{set_dir.name}-{p.stem}.bvh", short_bvh(p.read_text(errors="replace")))
else:
    print(f"seed.py: {MOCAP} not found; BVH seeds are only the hand-written one", file=sys.stderr)
put("bvh_reader", "tiny.bvh", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT Leg\n {\n  OFFSET 0 -1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 -1 0\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.033333\n0 1 0 0 0 0 10 0 0\n0 1 0.1 0 0 0 12 0 0\n")

# Footprints: every example as JSON and as RON; the first 12 for compose.
for p in sorted((ROOT / "examples").glob("*.json")):
    text = p.read_text()
    put("footprints", p.name, text)
    put("compose", p.name, json.dumps({"footprints": json.loads(text)["footprints"][:12]}))
    fps = json.loads(text)["footprints"]
    def ron_fp(f):
        parts = [f"foot: {f['foot']}", "position: (%r, %r, %r)" % tuple(float(v) for v in f["position"]), f"heading_deg: {float(f['heading_deg'])!r}"]
        if "behaviour" in f:
            parts.append(f"behaviour: Some(\"{f['behaviour']}\")")
        if "time" in f:
            parts.append(f"time: Some({float(f['time'])!r})")
        return "(" + ", ".join(parts) + ")"
    put("footprints", p.stem + ".ron", "(footprints: [" + ", ".join(ron_fp(f) for f in fps) + "])")
# Binary seeds for compose (6 bytes per footprint: flags, dx, dy, dz, dheading, dt).
walk = b"".join(bytes([i & 1 | 0x10, 7 if i & 1 else 0xF9, 0, 26, 0, 55]) for i in range(8))
put("compose", "walk.bin", walk)

# Databases: headers with the right and wrong versions, RON headers, and the
# start of the cached real database.
for magic in (b"STEPWBN\0", b"STEPWDB\0"):
    for version in (1, 2, 3, 4, 5):
        put("database", f"{magic[:7].decode().lower()}-v{version}", magic + struct.pack("<I", version) + b"\x00" * 16)
put("database", "bundle.ron", '(kind: "stepwise database", format_version: 4, steps: (format_version: 3))')
put("database", "steps.ron", "(format_version: 3, set: \"x\", steps: [])")
real = ROOT / "out/cache/cmu-deepmimic.stepdb"
if real.is_file():
    put("database", "real-prefix", real.read_bytes()[:4096])
print(f"seeds in {CORPUS}: " + ", ".join(f"{d.name} {len(list(d.iterdir()))}" for d in sorted(CORPUS.iterdir())))

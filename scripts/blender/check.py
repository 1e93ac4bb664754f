"""Opens a BVH or glTF file in Blender (headless) and reports what it read.

Run: blender -b --factory-startup --python scripts/blender/check.py -- IN OUT.json [TIMES]

IN ending in .bvh is read with Blender's BVH importer (bpy.ops.import_anim.bvh,
axis conversion and scale left at their defaults), .gltf/.glb with its glTF
importer (which needs numpy). OUT.json gets: the armature's bone names in
file order, the animation's frame range and the scene's frame rate, and for
each sampled time (TIMES: comma-separated seconds from the first frame,
default 0) the world position of every bone's head (Blender units, Blender's
Z-up world). The BVH importer puts the file's first frame at scene frame 1
and sets the scene's rate to the file's; the glTF importer keys time t at
scene frame t × the scene's rate (24 by default). Any exception is written
as {"error": ...} and the exit status is 1, so a caller can tell a failed
import from a wrong one.
"""
import builtins
import json
import sys
import traceback

import bpy


def patch_bvh_importer():
    """Debian's Blender 3.4 runs on Python 3.11, where its BVH importer's
    open(path, 'rU') raises ValueError (the 'U' mode was removed in 3.11;
    upstream Blender 3.5 dropped it). Give that module an open() without 'U'.
    This changes how the importer opens the file, not how it parses it."""
    try:
        from io_anim_bvh import import_bvh
    except ImportError:
        return

    def open_without_u(file, mode="r", *args, **kwargs):
        return builtins.open(file, mode.replace("U", ""), *args, **kwargs)

    import_bvh.open = open_without_u


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    path, out = argv[0], argv[1]
    times = [float(t) for t in argv[2].split(",")] if len(argv) > 2 else [0.0]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    if path.lower().endswith(".bvh"):
        patch_bvh_importer()
        bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True)
        first_frame = 1
    else:
        bpy.ops.import_scene.gltf(filepath=path)
        first_frame = None
    arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    if len(arms) != 1:
        raise RuntimeError(f"expected one armature, found {len(arms)}")
    arm = arms[0]
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        raise RuntimeError("the armature has no animation")
    start, end = action.frame_range
    if first_frame is None:
        first_frame = int(round(start))
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    report = {
        "blender": bpy.app.version_string,
        "bones": [b.name for b in arm.data.bones],
        "frame_range": [start, end],
        "fps": fps,
        "fcurves": len(action.fcurves),
        "frames": [],
    }
    for t in times:
        x = first_frame + t * fps
        whole = int(x // 1)
        scene.frame_set(whole, subframe=x - whole)
        report["frames"].append({
            pb.name: list(arm.matrix_world @ pb.head) for pb in arm.pose.bones
        })
    with open(out, "w") as fh:
        json.dump(report, fh)


try:
    main()
except Exception:
    with open(sys.argv[sys.argv.index("--") + 2], "w") as fh:
        json.dump({"error": traceback.format_exc()}, fh)
    sys.exit(1)

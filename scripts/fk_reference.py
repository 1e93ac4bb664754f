#!/usr/bin/env python3
"""Reference forward kinematics of a BVH file, computed by bvhio (an independent implementation).

Usage: python3 scripts/fk_reference.py <input.bvh> <output.csv>

Writes `frame,joint_name,x,y,z`: the world position of every joint, and of every End Site, on every
frame, in the file's length units and axes, rows of one frame in file (depth-first) order. An End Site
is named `<parent joint name>/End Site`.

Used by `tests/tests/fk_reference.rs`, which compares these positions with `mocap_io::fk`.
Install the dependencies with `pip install -r scripts/requirements.txt`.

How bvhio is used, and why it is independent of mocap-io (checked by reading bvhio 1.5.4 and
spatial-transform 1.3.3 in site-packages):

* Parsing is bvhio's own (`bvhio.readAsBvh`, bvhio/lib/Parser.py). For each joint and frame it starts
  from the OFFSET and replaces the components named by position channels with their values, on any
  joint, not only the root (`_deserializeMotion`); the rotation channels are turned into a quaternion
  by `SpatialTransform.Euler.toQuatFrom(radians, order=<rotation channels in file order>,
  extrinsic=False)`, which multiplies `glm.rotate` (PyGLM, i.e. C++ GLM) quaternions in the listed
  order: R = R_first * R_second * R_third (intrinsic), the usual BVH convention.
* Forward kinematics is bvhio's own hierarchy (`bvhio.convertBvhToHierarchy(...).loadRestPose()`,
  which is what `bvhio.readAsHierarchy` does): it re-expresses every joint with a rest rotation
  that points the bone along +Y and converts keyframes accordingly, then `Joint.loadPose(frame)`
  and `Transform.PositionWorld` (= parent SpaceWorld mat4 * local position, recursively) give world
  positions. None of this shares code or conventions with mocap-io (glam, Rust): different Euler
  composition code, quaternion library, matrix path (4x4 matrices vs. quaternion-vector) and even a
  different internal parameterisation of the rest pose.
* Precision: PyGLM's vec3/quat/mat4 are single precision (float32), so the reference is accurate to
  roughly 1e-7 relative (about 1e-5 file units here), far inside the test tolerance of 1e-4 m.
* End Sites: bvhio's hierarchy has no End Site nodes; it keeps one `EndSite` offset per parsed joint
  (`BvhJoint.EndSite`) and defaults it to (0, 1, 0) when the file has none. To get their world
  positions from bvhio's own FK, each End Site is added to the parsed structure as a child joint with
  no channels and a constant keyframe (OFFSET position, identity rotation) -- exactly what bvhio's
  parser produces for a `JOINT` with `CHANNELS 0` -- before the hierarchy is built. bvhio only
  represents End Sites of leaf joints, so the script checks that the file has exactly one End Site
  per leaf joint and no other, and fails otherwise.
"""

import sys


def fail(message: str, code: int = 2) -> None:
    print(f"fk_reference.py: {message}", file=sys.stderr)
    sys.exit(code)


REQUIRED_BVHIO = "1.5.4"
INSTALL_HINT = "run `pip install -r scripts/requirements.txt`"

try:
    from importlib.metadata import version

    import bvhio
    from SpatialTransform import Pose
except ImportError as e:  # ModuleNotFoundError included
    fail(f"cannot import bvhio ({e}); {INSTALL_HINT}", 3)

if version("bvhio") != REQUIRED_BVHIO:
    fail(f"bvhio {version('bvhio')} is installed, {REQUIRED_BVHIO} is required; {INSTALL_HINT}", 3)


def end_site_parents(path: str) -> list[str]:
    """Names of the joints whose block holds an `End Site`, in file order (a plain token scan of the
    HIERARCHY section; only used to check that bvhio's leaf joints are exactly those)."""
    parents, stack = [], []
    pending = None
    with open(path, "r") as f:
        for line in f:
            tokens = line.split()
            if not tokens:
                continue
            head = tokens[0]
            if head == "MOTION":
                break
            if head in ("ROOT", "JOINT"):
                pending = tokens[1] if len(tokens) > 1 else ""
            elif head == "End":
                parents.append(stack[-1] if stack else "")
                pending = None
            elif head == "{":
                stack.append(pending)
                pending = None
            elif head == "}":
                stack.pop()
    return parents


def main() -> None:
    if len(sys.argv) != 3:
        fail("usage: fk_reference.py <input.bvh> <output.csv>")
    bvh_path, csv_path = sys.argv[1], sys.argv[2]

    container = bvhio.readAsBvh(bvh_path)
    frames = container.FrameCount

    leaves = [j for j, _, _ in container.Root.layout() if not j.Children]
    expected = end_site_parents(bvh_path)
    if [j.Name for j in leaves] != expected:
        fail(
            "bvhio keeps End Sites only on leaf joints; leaf joints "
            f"{[j.Name for j in leaves]} differ from the joints with an End Site {expected}"
        )
    for leaf in leaves:
        site = bvhio.BvhJoint(f"{leaf.Name}/End Site", leaf.EndSite)
        # What bvhio's parser builds for a joint without channels: OFFSET position, no rotation.
        site.Keyframes = [Pose(site.Offset) for _ in range(frames)]
        leaf.Children.append(site)

    root = bvhio.convertBvhToHierarchy(container.Root).loadRestPose(recursive=True)
    layout = [joint for joint, _, _ in root.layout()]

    with open(csv_path, "w", newline="\n") as out:
        out.write("frame,joint_name,x,y,z\n")
        for frame in range(frames):
            root.loadPose(frame, recursive=True)
            rows = []
            for joint in layout:
                p = joint.PositionWorld
                # 9 significant digits represent a float32 exactly.
                rows.append(f"{frame},{joint.Name},{p.x:.9g},{p.y:.9g},{p.z:.9g}\n")
            out.write("".join(rows))


if __name__ == "__main__":
    main()

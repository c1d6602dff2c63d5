"""The checks that `tree-viewer --json` results share, for check_viewer.py and
check_viewer_forest.py (imported from their own folder, as png_image is)."""
import json
import sys


def load(path):
    """The JSON result the viewer wrote to `path`."""
    with open(path) as f:
        return json.load(f)


def check_frames(result, frames, failures, posed=True):
    """FRAMES frames ran, each at a new time and, where `posed`, each posed."""
    if result["frames"] != frames:
        failures.append(f"ran {result['frames']} frames, not {frames}")
    if result["distinctTimes"] != frames:
        failures.append(f"{result['distinctTimes']} distinct times in {frames} frames")
    if posed and result["posedFrames"] != frames:
        failures.append(f"{result['posedFrames']} of {frames} frames posed")


def check_primitives(result, tessellated, failures, refined=True):
    """Untessellated, exactly the base meshes' triangles; tessellated, more of them (the camera
    refines) or, where not `refined`, at least as many."""
    base, primitives = result["baseTriangles"], result["primitives"]
    if not base > 0:
        failures.append(f"base triangles {base}")
    if result["tessellation"] != tessellated:
        failures.append(f"tessellation {result['tessellation']}, expected {tessellated}")
    if not tessellated and primitives != base:
        failures.append(f"{primitives} primitives untessellated, base meshes {base}")
    if tessellated and not (primitives > base if refined else primitives >= base):
        failures.append(f"{primitives} primitives tessellated, base meshes {base}")


def finish(failures, result, message):
    """Exits naming every failure and the result, or prints `message`."""
    if failures:
        sys.exit("; ".join(failures) + f"\n{result}")
    print(message)

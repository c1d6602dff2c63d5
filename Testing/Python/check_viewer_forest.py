#!/usr/bin/env python3
"""Checks `tree-viewer --forest FOREST --frames N --json` output.

usage: check_viewer_forest.py RESULT.json FRAMES TREES SOURCES FAILED on|off|near [IMAGE.png]

The viewer drew the forest file (not the grid of copies): TREES trees loaded and all of
them drawn ("near": some, the nearest fill the view), from SOURCES source trees, FAILED trees failed; FRAMES frames, each at a new
time and (tessellating) each with new poses on the GPU. Primitives: at least the base
meshes' triangles when tessellating ("near": more, the camera refines), exactly those
when not ("off"). IMAGE: the PNG --image wrote shows bark (brown pixels) across the
width of the view, none of it cut by the left or right edge (the camera frames the whole
forest).
"""
import json
import sys

from png_image import read_png


def main():
    if len(sys.argv) not in (7, 8):
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        result = json.load(f)
    frames, trees, sources, failed = (int(a) for a in sys.argv[2:6])
    mode = sys.argv[6]
    failures = []
    if "forest" not in result:
        failures.append("not a forest file's run")
    drawn = result.get("instancesDrawn", 0)
    if result.get("trees") != trees or not (0 < drawn <= trees if mode == "near" else drawn == trees):
        failures.append(f"{result.get('trees')} trees, {result.get('instancesDrawn')} drawn, "
                        f"expected {trees}")
    if result.get("sourceTrees") != sources:
        failures.append(f"{result.get('sourceTrees')} source trees, expected {sources}")
    if len(result.get("failedTrees", [])) != failed:
        failures.append(f"failed trees {result.get('failedTrees')}, expected {failed}")
    if result["frames"] != frames or result["distinctTimes"] != frames:
        failures.append(f"{result['frames']} frames at {result['distinctTimes']} times, "
                        f"expected {frames}")
    base, primitives = result["baseTriangles"], result["primitives"]
    if not base > 0:
        failures.append(f"base triangles {base}")
    if mode == "off":
        if result["tessellation"] or primitives != base:
            failures.append(f"untessellated: {primitives} primitives, base meshes {base}")
    else:
        if not result["tessellation"] or primitives < base or (mode == "near" and primitives <= base):
            failures.append(f"tessellated ({mode}): {primitives} primitives, base meshes {base}")
        if result["posedFrames"] != frames:
            failures.append(f"{result['posedFrames']} of {frames} frames posed")
    if len(sys.argv) > 7:
        width, height, channels, rows = read_png(sys.argv[7])
        columns, bark = set(), 0
        for line in rows[: int(0.75 * height)]:  # above the overlay text
            for x in range(width):
                r, g, b = line[x * channels:x * channels + 3]
                if r > b + 25 and r < 250:
                    bark += 1
                    columns.add(x)
        share = bark / (width * height)
        if share < 0.005:
            failures.append(f"{sys.argv[7]}: {100 * share:.2f} % bark pixels, the forest is not seen")
        elif min(columns) > width / 3 or max(columns) < 2 * width / 3:
            failures.append(f"{sys.argv[7]}: bark only in columns {min(columns)}-{max(columns)}")
        elif min(columns) == 0 or max(columns) == width - 1:
            failures.append(f"{sys.argv[7]}: the forest is cut by the edge of the view")
    if failures:
        sys.exit("; ".join(failures) + f"\n{result}")
    print(f"forest viewer OK: {trees} trees, {primitives} primitives, {result['fps']:.1f} fps")


if __name__ == "__main__":
    main()

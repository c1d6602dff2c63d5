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
import sys

from png_image import read_png
from viewer_result import check_frames, check_primitives, finish, load


def main():
    if len(sys.argv) not in (7, 8):
        sys.exit(__doc__)
    result = load(sys.argv[1])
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
    # poses are checked while tessellating only: the forest's instances are posed on the GPU
    check_frames(result, frames, failures, posed=mode != "off")
    check_primitives(result, mode != "off", failures, refined=mode == "near")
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
    finish(failures, result,
           f"forest viewer OK: {trees} trees, {result['primitives']} primitives, {result['fps']:.1f} fps")


if __name__ == "__main__":
    main()

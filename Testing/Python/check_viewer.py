#!/usr/bin/env python3
"""Checks `tree-viewer --frames N --json` output.

usage: check_viewer.py RESULT.json FRAMES WIND MAXLEVEL on|off [TREES [IMAGE.png]]

The viewer ran FRAMES steps at a positive frame rate, ended with the given wind
strength, maximum tessellation level and tessellation state (what its --keys set),
drew every frame posed (by the mapper, or on the CPU while tessellation is off), at
a new time each frame. Primitives: more than the base meshes' triangles when
tessellating (the default camera refines the trunk), exactly those when not.
TREES (default 1): the number of trees drawn (--forest); IMAGE: a PNG file that
--image wrote.
"""
import sys

from viewer_result import check_frames, check_primitives, finish, load


def main():
    if len(sys.argv) not in (6, 7, 8):
        sys.exit(__doc__)
    result = load(sys.argv[1])
    frames, wind, level = int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    tessellation = sys.argv[5] == "on"
    failures = []
    trees = int(sys.argv[6]) if len(sys.argv) > 6 else 1
    if result["trees"] != trees:
        failures.append(f"{result['trees']} trees, expected {trees}")
    if len(sys.argv) > 7:
        with open(sys.argv[7], "rb") as f:
            if f.read(8) != b"\x89PNG\r\n\x1a\n":
                failures.append(f"{sys.argv[7]} is not a PNG file")
    if not result["fps"] > 0:
        failures.append(f"fps {result['fps']}")
    if abs(result["wind"] - wind) > 1e-9 or result["maxLevel"] != level:
        failures.append(f"wind {result['wind']} level {result['maxLevel']}, expected {wind} {level}")
    check_frames(result, frames, failures)
    check_primitives(result, tessellation, failures)
    finish(failures, result,
           f"viewer OK: {frames} frames at {result['fps']:.1f} fps, {result['primitives']} primitives")


if __name__ == "__main__":
    main()

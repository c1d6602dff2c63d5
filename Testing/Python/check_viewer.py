#!/usr/bin/env python3
"""Checks `tree-viewer --frames N --json` output.

usage: check_viewer.py RESULT.json FRAMES WIND MAXLEVEL on|off

The viewer ran FRAMES steps at a positive frame rate, ended with the given wind
strength, maximum tessellation level and tessellation state (what its --keys set),
drew every frame posed (by the mapper, or on the CPU while tessellation is off), at
a new time each frame. Primitives: more than the base mesh's triangles when
tessellating (the default camera refines the trunk), exactly those when not.
"""
import json
import sys


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        result = json.load(f)
    frames, wind, level = int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    tessellation = sys.argv[5] == "on"
    failures = []
    if result["frames"] != frames:
        failures.append(f"ran {result['frames']} frames, not {frames}")
    if not result["fps"] > 0:
        failures.append(f"fps {result['fps']}")
    if abs(result["wind"] - wind) > 1e-9 or result["maxLevel"] != level:
        failures.append(f"wind {result['wind']} level {result['maxLevel']}, expected {wind} {level}")
    if result["tessellation"] != tessellation:
        failures.append(f"tessellation {result['tessellation']}, expected {tessellation}")
    if result["posedFrames"] != frames:
        failures.append(f"{result['posedFrames']} of {frames} frames posed")
    if result["distinctTimes"] != frames:
        failures.append(f"{result['distinctTimes']} distinct times in {frames} frames")
    base = result["baseTriangles"]
    if tessellation and not result["primitives"] > base:
        failures.append(f"{result['primitives']} primitives tessellated, base mesh {base}")
    if not tessellation and result["primitives"] != base:
        failures.append(f"{result['primitives']} primitives untessellated, base mesh {base}")
    if failures:
        sys.exit("; ".join(failures) + f"\n{result}")
    print(f"viewer OK: {frames} frames at {result['fps']:.1f} fps, {result['primitives']} primitives")


if __name__ == "__main__":
    main()

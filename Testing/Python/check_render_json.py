#!/usr/bin/env python3
"""Checks `tree-remodel render --json` output.

usage: check_render_json.py RESULT.json tessellated|static [SOURCE.obj]

tessellated: the draw went through the tessellation stages and generated primitives
(at least the base mesh's triangles). static: primitives equal the triangle count
of SOURCE.obj's branch faces (every group but the Leaf groups, which the reader sends
to its leaf port), counted here independently of VTK.
"""
import json
import sys


def branch_triangles(path):
    triangles = 0
    group = ""
    with open(path) as obj:
        for line in obj:
            if line.startswith("g "):
                group = line.split(None, 1)[1].strip() if len(line.split()) > 1 else ""
            elif line.startswith("f ") and not group.lower().startswith("leaf"):
                triangles += len(line.split()) - 3
    return triangles


def main():
    result = json.load(open(sys.argv[1]))
    mode = sys.argv[2]
    for key in ("primitives", "fps", "distance", "triangles_base"):
        if key not in result:
            sys.exit(f"no key {key} in {result}")
    if result["fps"] <= 0:
        sys.exit(f"fps {result['fps']} is not positive")
    if mode == "tessellated":
        if not result["tessellated"] or result["primitives"] <= 0:
            sys.exit(f"not tessellated: {result}")
        if result["primitives"] < result["triangles_base"]:
            sys.exit(f"fewer primitives than base triangles (nothing is culled by default): {result}")
    else:
        expected = branch_triangles(sys.argv[3])
        if result["primitives"] != expected:
            sys.exit(f"static primitives {result['primitives']}, the file has {expected} branch triangles")
    print("render json OK:", result["primitives"], "primitives")


if __name__ == "__main__":
    main()

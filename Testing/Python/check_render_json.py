#!/usr/bin/env python3
"""Checks `tree-remodel render --json` output.

usage: check_render_json.py RESULT.json tessellated|static [SOURCE.obj]
       check_render_json.py RESULT.json posed|static-posed TIME WIND

tessellated: the draw went through the tessellation stages and generated primitives
(at least the base mesh's triangles). static: primitives equal the triangle count
of SOURCE.obj's branch faces (every group but the Leaf groups, which the reader sends
to its leaf port), counted here independently of VTK. posed: tessellated as above, and the mapper
skinned the draw with bone poses (`posed`) at the requested TIME and WIND.
static-posed: vtkSkinDeformer posed the remodelled base mesh on the CPU, drawn with
vtkPolyDataMapper (primitives are its triangles).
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
    if mode in ("posed", "static-posed"):
        time, wind = float(sys.argv[3]), float(sys.argv[4])
        if result.get("posed") is not True:
            sys.exit(f"not posed: {result}")
        if result.get("time") != time or result.get("wind") != wind:
            sys.exit(f"posed at time {result.get('time')} wind {result.get('wind')}, "
                     f"asked for {time} and {wind}")
        mode = "tessellated" if mode == "posed" else "static-posed"
    elif result.get("posed") is not False or result.get("time") is not None:
        sys.exit(f"posed without --time: {result}")
    if mode == "tessellated":
        if not result["tessellated"] or result["primitives"] <= 0:
            sys.exit(f"not tessellated: {result}")
        if result["primitives"] < result["triangles_base"]:
            sys.exit(f"fewer primitives than base triangles (nothing is culled by default): {result}")
    elif mode == "static-posed":
        if result["tessellated"] or result["primitives"] != result["triangles_base"]:
            sys.exit(f"a posed static draw should draw the base mesh's triangles: {result}")
    else:
        expected = branch_triangles(sys.argv[3])
        if result["primitives"] != expected:
            sys.exit(f"static primitives {result['primitives']}, the file has {expected} branch triangles")
    print("render json OK:", result["primitives"], "primitives")


if __name__ == "__main__":
    main()

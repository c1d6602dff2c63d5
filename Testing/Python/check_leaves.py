#!/usr/bin/env python3
"""Leaves and the default level of detail of `tree-remodel render` / `animate`.

usage: check_leaves.py lod CLI FILE            the defaults at the paper's four distances
                                               (3.5 diagonals = 66.5): primitives fall
                                               monotonically over a range of at least 50x
       check_leaves.py draw CLI FILE TMP       leaves are drawn (green pixels, `leaves` in
                                               --json), --no-leaves draws none, and in the
                                               wind they move between two frames
       check_leaves.py vtp CLI FILE TMP        remodel --mesh --leaves, render M.vtp --leaves
                                               L.vtp draws them; leaves without bones are
                                               refused with an error and the bark is drawn
       check_leaves.py thinning CLI FILE       the leaves' level of detail: from 0.8 to 1.95
                                               diagonals the leaves drawn fall monotonically
                                               while their card area stays within 10 % of the
                                               unculled leaves'; --no-leaf-thinning draws all
                                               of them, --leaf-thinning sets the start
       check_leaves.py stray CLI FILE TMP      FILE with one more leaf far above the crown:
                                               render warns that it is far from every branch
                                               and hangs it on the nearest bone, and draws it
       check_leaves.py texture CLI FILE TMP    FILE copied beside a tree.mtl whose leaf
                                               material has map_Kd (red) and then also map_d
                                               (transparent): the leaves turn red, then vanish
"""
import json
import os
import subprocess
import sys

from png_image import read_png, write_png

PAPER = [13.5, 25.0, 45.5, 66.5]  # the paper's Table 1 distances; 66.5 = 3.5 diagonals


def run(args, expect_ok=True):
    p = subprocess.run(args, capture_output=True, text=True)
    if expect_ok and p.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({p.returncode}): {p.stderr}")
    return p


def render_json(cli, args):
    return json.loads(run([cli, "render"] + args + ["--json"]).stdout)


def green_mask(path):
    """Pixels that are leaf green (the bark is brown, the background white)."""
    width, height, channels, rows = read_png(path)
    mask = set()
    for y, row in enumerate(rows):
        for x in range(width):
            r, g, b = row[x * channels:x * channels + 3]
            if g > r + 20 and g > b + 20:
                mask.add((x, y))
    return mask


def colour_mask(path, test):
    width, height, channels, rows = read_png(path)
    return sum(1 for row in rows for x in range(width)
               if test(*row[x * channels:x * channels + 3]))


def texture(cli, file, tmp):
    folder = os.path.join(tmp, "leaf-texture")
    os.makedirs(folder, exist_ok=True)
    obj = os.path.join(folder, "tree.obj")
    open(obj, "w").write(open(file).read())
    write_png(os.path.join(folder, "red.png"), 8, 8, (230, 20, 20, 255))
    write_png(os.path.join(folder, "clear.png"), 8, 8, (0, 0, 0, 255))
    red = lambda r, g, b: r > 150 and g < 90 and b < 90
    green = lambda r, g, b: g > r + 20 and g > b + 20
    size = ["--size", "200x250", "--frames", "1"]
    open(os.path.join(folder, "tree.mtl"), "w").write("newmtl bark\nKd 0.5 0.4 0.3\nnewmtl leaf\nmap_Kd red.png\n")
    image = os.path.join(folder, "red.png.render.png")
    j = render_json(cli, [obj] + size + ["--image", image])
    if not j["leaf_texture"].endswith("red.png") or colour_mask(image, red) < 200 or colour_mask(image, green) > 0:
        sys.exit(f"map_Kd not used: {j['leaf_texture']}, {colour_mask(image, red)} red pixels")
    # map_d: its first channel is the alpha (0 here): every leaf fragment is cut away.
    open(os.path.join(folder, "tree.mtl"), "w").write("newmtl leaf\nmap_Kd red.png\nmap_d -bm 1 clear.png\n")
    j = render_json(cli, [obj] + size + ["--image", image])
    if colour_mask(image, red) > 0 or colour_mask(image, green) > 0 or j["leaves"] <= 0:
        sys.exit(f"map_d not used: {colour_mask(image, red)} red pixels")
    # No such material: the built-in leaf.
    open(os.path.join(folder, "tree.mtl"), "w").write("newmtl bark\nKd 0.5 0.4 0.3\n")
    j = render_json(cli, [obj] + size + ["--image", image])
    if j["leaf_texture"] != "built-in" or colour_mask(image, green) < 200:
        sys.exit(f"no built-in leaf: {j['leaf_texture']}")
    print("texture OK: map_Kd, map_d and the built-in leaf")


def lod(cli, file):
    diagonal = render_json(cli, [file, "--frames", "1", "--size", "40x50", "--no-leaves"])["diagonal"]
    counts, leaves = [], []
    for paper in PAPER:
        d = paper / 66.5 * 3.5 * diagonal
        j = render_json(cli, [file, "--frames", "1", "--size", "400x500", "--distance", str(d),
                              "--no-leaves"])
        if not j["tessellated"]:
            sys.exit(f"not tessellated at {d}: {j}")
        counts.append(j["primitives"])
        print(f"paper distance {paper}: {d:.3f} world, {j['primitives']} primitives, "
              f"parameters {j['parameters']}")
        w = render_json(cli, [file, "--frames", "1", "--size", "400x500", "--distance", str(d)])
        if w["primitives"] != j["primitives"]:
            sys.exit(f"the bark changed with the leaves at {d}: {w['primitives']}")
        leaves.append(w["leaves"])
        print(f"  with leaves: {w['leaves']} leaves, {w['leaf_triangles']} leaf triangles, "
              f"{w['primitives'] + w['leaf_triangles']} triangles in all")
    if any(a <= b for a, b in zip(counts, counts[1:])):
        sys.exit(f"primitives do not fall monotonically: {counts}")
    # Leaves go with their culled twigs: fewer far than near, never more.
    if any(a < b for a, b in zip(leaves, leaves[1:])) or not leaves[-1] < leaves[0]:
        sys.exit(f"leaves do not fall with distance: {leaves}")
    if counts[0] < 50 * counts[-1]:
        sys.exit(f"primitive range {counts[0] / counts[-1]:.1f}x is under 50x: {counts}")
    print(f"LOD OK: {counts}, range {counts[0] / counts[-1]:.1f}x")


def thinning(cli, file):
    diagonal = render_json(cli, [file, "--frames", "1", "--size", "40x50", "--no-leaves"])["diagonal"]
    drawn = []
    for k in (0.8, 1.0, 1.1, 1.25, 1.4, 1.55, 1.7, 1.85, 1.95):
        j = render_json(cli, [file, "--frames", "1", "--size", "100x125", "--distance",
                              str(k * diagonal)])
        start = j["parameters"]["leaf_thinning_start"]
        if abs(start - diagonal) > 1e-9 * diagonal:
            sys.exit(f"the default thinning start is {start}, not one diagonal ({diagonal})")
        unculled, area = j["leaves_unculled"], j["leaf_area"]
        print(f"{k} diagonals: {j['leaves']} leaves drawn of {unculled} unculled, "
              f"card area {area:.2f}, {j['leaf_triangles']} leaf triangles")
        if unculled == 0 or abs(area / unculled - 1.0) > 0.1:
            sys.exit(f"the card area {area} is not that of {unculled} leaves at {k} diagonals")
        if j["leaf_triangles"] < j["leaves"]:
            sys.exit(f"{j['leaf_triangles']} triangles for {j['leaves']} leaves")
        drawn.append(j["leaves"])
    if any(a < b for a, b in zip(drawn, drawn[1:])) or not drawn[-1] < 0.5 * drawn[0]:
        sys.exit(f"the leaves drawn do not fall with distance: {drawn}")
    far = ["--frames", "1", "--size", "100x125", "--distance", str(1.7 * diagonal)]
    off = render_json(cli, [file] + far + ["--no-leaf-thinning"])
    if off["leaves"] != off["leaves_unculled"] or off["parameters"]["leaf_thinning_start"] != 0:
        sys.exit(f"--no-leaf-thinning thinned: {off['leaves']} of {off['leaves_unculled']}")
    late = render_json(cli, [file] + far + ["--leaf-thinning", "1.4d"])
    if not drawn[6] < late["leaves"] < off["leaves"]:
        sys.exit(f"--leaf-thinning 1.4d: {late['leaves']} leaves, default {drawn[6]}, "
                 f"none {off['leaves']}")
    if run([cli, "render", file, "--leaf-thinning", "near"], expect_ok=False).returncode == 0:
        sys.exit("--leaf-thinning near was accepted")
    print(f"thinning OK: {drawn}")


def stray(cli, file, tmp):
    text = open(file).read()
    vertices = sum(1 for line in text.splitlines() if line.startswith("v "))
    lines = [line.split() for line in text.splitlines() if line.startswith("v ")]
    top = max(float(v[2]) for v in lines)
    high = top + 3.0 * (top - min(float(v[2]) for v in lines))  # far above the crown
    obj = os.path.join(tmp, "stray-leaf.obj")
    open(obj, "w").write(text + "\ng LeafStray\nusemtl leaf\n"
                         f"v 0 {high} 0\nv 0.3 {high} 0\nv 0.3 {high + 0.4} 0\nv 0 {high + 0.4} 0\n"
                         f"f {vertices + 1} {vertices + 2} {vertices + 3} {vertices + 4}\n")
    base = render_json(cli, [file, "--frames", "1", "--size", "80x100", "--no-leaf-thinning"])
    p = run([cli, "render", obj, "--frames", "1", "--size", "80x100", "--no-leaf-thinning",
             "--json"])
    j = json.loads(p.stdout)
    if "far from every branch" not in p.stderr or "attached to the nearest bone" not in p.stderr:
        sys.exit(f"no warning for the stray leaf: {p.stderr!r}")
    if j["leaves_unculled"] != base["leaves_unculled"] + 1 or j["primitives"] <= 0:
        sys.exit(f"the stray leaf was not kept: {j['leaves_unculled']} leaves, "
                 f"{base['leaves_unculled']} without it")
    print(f"stray OK: {p.stderr.strip().splitlines()[0]}")


def draw(cli, file, tmp):
    with_leaves = os.path.join(tmp, "leaves-on.png")
    without = os.path.join(tmp, "leaves-off.png")
    size = ["--size", "200x250", "--frames", "1"]
    on = render_json(cli, [file] + size + ["--image", with_leaves])
    off = render_json(cli, [file] + size + ["--image", without, "--no-leaves"])
    if on.get("leaves", 0) <= 0 or on.get("leaf_triangles", 0) < on["leaves"]:
        sys.exit(f"no leaves drawn: {on}")
    if off.get("leaves") != 0:
        sys.exit(f"--no-leaves drew leaves: {off}")
    if on["primitives"] != off["primitives"]:
        sys.exit(f"the bark changed with the leaves: {on['primitives']} vs {off['primitives']}")
    green_on, green_off = green_mask(with_leaves), green_mask(without)
    if len(green_on) < 200 or len(green_off) > 0:
        sys.exit(f"leaf pixels: {len(green_on)} with leaves, {len(green_off)} without")
    # In the wind, 0.5 s apart: the leaves move with the branches.
    frames = os.path.join(tmp, "leaves-wind")
    run([cli, "animate", file, "--frames", "2", "--fps", "2", "--wind", "3", "--size", "200x250",
         "--out", frames])
    a = green_mask(os.path.join(frames, "frame_0000.png"))
    b = green_mask(os.path.join(frames, "frame_0001.png"))
    moved = len(a ^ b)
    if len(a) < 200 or moved < 0.05 * len(a):
        sys.exit(f"leaves in the wind: {len(a)} leaf pixels, {moved} changed")
    print(f"draw OK: {on['leaves']} leaves, {len(green_on)} leaf pixels; in the wind "
          f"{moved} of {len(a)} changed")


def vtp(cli, file, tmp):
    mesh = os.path.join(tmp, "leaves-mesh.vtp")
    leaves = os.path.join(tmp, "leaves-leaves.vtp")
    for f in (mesh, leaves):
        if os.path.exists(f):
            os.remove(f)
    out = run([cli, "remodel", file, "--mesh", mesh, "--leaves", leaves]).stdout
    if "leaves: " not in out:
        sys.exit(f"remodel did not report the leaves: {out}")
    direct = render_json(cli, [file, "--frames", "1", "--size", "80x100"])
    saved = render_json(cli, [mesh, "--leaves", leaves, "--frames", "1", "--size", "80x100",
                              "--time", "0.5"])
    if saved["leaves"] != direct["leaves"] or saved["leaves"] <= 0:
        sys.exit(f"saved leaves {saved['leaves']}, remodelled {direct['leaves']}")
    # A hand-made leaf file: the same cards without their bones.
    text = open(leaves, "rb").read()
    cut = text.find(b"<AppendedData")
    head = text[:cut if cut >= 0 else len(text)].replace(b'Name="BoneIds"', b'Name="Nothing"')
    bare = os.path.join(tmp, "leaves-bare.vtp")
    open(bare, "wb").write(head + (text[cut:] if cut >= 0 else b""))
    p = run([cli, "render", mesh, "--leaves", bare, "--frames", "1", "--size", "80x100", "--json"],
            expect_ok=False)
    if p.returncode != 0:
        sys.exit(f"the bark was not drawn: {p.stderr}")
    j = json.loads(p.stdout)
    if "leaves refused" not in p.stderr or "without bones" not in p.stderr or bare not in p.stderr \
            or j["leaves"] != 0 or j["primitives"] <= 0:
        sys.exit(f"bone-less leaves: stderr {p.stderr!r}, {j}")
    # remodel --leaves needs --mesh.
    if run([cli, "remodel", file, "--leaves", leaves], expect_ok=False).returncode == 0:
        sys.exit("remodel --leaves without --mesh succeeded")
    print(f"vtp OK: {saved['leaves']} leaves read back; bone-less leaves refused")


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "lod":
        lod(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 5 and sys.argv[1] == "draw":
        draw(sys.argv[2], sys.argv[3], sys.argv[4])
    elif len(sys.argv) == 5 and sys.argv[1] == "vtp":
        vtp(sys.argv[2], sys.argv[3], sys.argv[4])
    elif len(sys.argv) == 5 and sys.argv[1] == "stray":
        stray(sys.argv[2], sys.argv[3], sys.argv[4])
    elif len(sys.argv) == 4 and sys.argv[1] == "thinning":
        thinning(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 5 and sys.argv[1] == "texture":
        texture(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()

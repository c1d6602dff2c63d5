"""A forest shown as "Tree Tessellation" (issue 18): the Tree Forest Reader's placement
table, remodelled, drawn by the representation's forest path (vtkTreeForestMapper). Checks,
through the representation's LastStatistics (JSON, per source tree and per instance):
  - the forest path is taken and every tree is drawn, tessellated, with well more triangles
    than its base mesh, the nearest instance of each source finer than its farthest;
  - level 1 and Tessellation off give each instance exactly its base triangles;
  - a level cull distance between the near and the far trees thins the far ones only;
  - the image shows the trees where a plain Surface render of the remodelled meshes, placed
    in Python, shows them (silhouette overlap), not at the source coordinates;
  - the leaves (Group Datasets of the Mesh and Leaves outputs, each converted to a
    multiblock) are all drawn, green, beside the tessellated bark, and none with Leaves off;
  - Tree Wind's posed forest is drawn posed, and moves between two times.

    pvbatch test_forest_representation.py PLUGIN FOREST.csv OUT_DIR
"""
import json
import os
import sys

from paraview.simple import (ConvertToMultiBlock, CreateRenderView, GroupDatasets, Hide,
                             LoadPlugin, OutputPort, PVTrivialProducer, Render, SaveScreenshot, Show)
from vtkmodules.vtkCommonTransforms import vtkTransform
from vtkmodules.vtkFiltersCore import vtkAppendPolyData
from vtkmodules.vtkFiltersGeneral import vtkTransformPolyDataFilter
from vtkmodules.vtkIOImage import vtkPNGReader

plugin_path, forest_path, out_dir = sys.argv[1:4]
os.makedirs(out_dir, exist_ok=True)
LoadPlugin(plugin_path, remote=False, ns=globals())

reader = TreeForestReader(FileName=forest_path)  # noqa: F821 (made by LoadPlugin)
remodel = TreeRemodel(Input=OutputPort(reader, 0), Leaves=OutputPort(reader, 1))  # noqa: F821
remodel.UpdatePipeline()
forest = remodel.GetClientSideObject().GetOutputDataObject(0)
leaf_forest = remodel.GetClientSideObject().GetOutputDataObject(2)
blocks = forest.GetNumberOfPartitionedDataSets()
base = {}         # ForestTreeId -> base triangles
leaf_counts = {}  # ForestTreeId -> leaves
for b in range(blocks):
    tree = forest.GetPartition(b, 0)
    tree_id = int(tree.GetFieldData().GetArray("ForestTreeId").GetTuple1(0))
    base[tree_id] = tree.GetNumberOfCells()
    leaves = leaf_forest.GetPartition(b, 0)
    ids = leaves.GetCellData().GetArray("LeafId") if leaves else None
    leaf_counts[tree_id] = len({int(ids.GetTuple1(i)) for i in range(ids.GetNumberOfTuples())}) if ids else 0
assert blocks >= 6 and all(n > 0 for n in base.values()), (blocks, base)
assert all(n > 0 for n in leaf_counts.values()), leaf_counts
print(f"forest: {blocks} trees, base triangles {sorted(set(base.values()))}, "
      f"{sum(leaf_counts.values())} leaves")

size = [400, 300]
background = [1.0, 1.0, 1.0]
bark = [0.45, 0.3, 0.15]
view = CreateRenderView()
view.ViewSize = size
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = background


def show(source, representation, port=0):
    rep = Show(OutputPort(source, port), view)
    rep.Representation = representation
    rep.ColorArrayName = ['POINTS', '']  # solid colour
    rep.DiffuseColor = bark
    rep.AmbientColor = bark
    return rep


rep = show(remodel, "Tree Tessellation")
assert rep.GetProperty("LastStatistics") is not None, "no LastStatistics property"
rep.ForestPerInstanceStatistics = 1
Render(view)  # paraview.simple resets the camera on a view's first render

# The planted grid, from the placements (x, z on the ground, y up): the camera in front of
# the grid, a little above it, so that one row is near and the last far.
positions = []
for b in range(blocks):
    m = forest.GetPartition(b, 0).GetFieldData().GetArray("TreePlacement").GetTuple(0)
    positions.append((m[3], m[7], m[11]))
xs = [p[0] for p in positions]
zs = [p[2] for p in positions]
centre = [0.5 * (min(xs) + max(xs)), 5.0, 0.5 * (min(zs) + max(zs))]
camera = [centre[0], 12.0, max(zs) + 40.0]
view.CameraFocalPoint = centre
view.CameraPosition = camera
view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraParallelProjection = 0
view.CameraViewAngle = 30


def distance(p):
    # to the trunk's middle (the trees are about 10 units tall)
    return sum((p[i] + (5.0 if i == 1 else 0.0) - camera[i]) ** 2 for i in range(3)) ** 0.5


def statistics():
    Render(view)
    rep.UpdatePropertyInformation()
    stats = json.loads(rep.GetProperty("LastStatistics").GetElement(0))
    assert stats["path"] == "forest", f"not drawn as a forest: {stats['path']}"
    return stats


def foreground(path):
    """The set of pixels of the PNG at `path` that differ from the background."""
    png = vtkPNGReader()
    png.SetFileName(path)
    png.Update()
    scalars = png.GetOutput().GetPointData().GetScalars()
    bg = [round(255 * c) for c in background]
    return {i for i in range(scalars.GetNumberOfTuples())
            if any(abs(scalars.GetComponent(i, c) - bg[c]) > 8 for c in range(3))}


def green_pixels(path):
    png = vtkPNGReader()
    png.SetFileName(path)
    png.Update()
    scalars = png.GetOutput().GetPointData().GetScalars()
    green = 0
    for i in range(scalars.GetNumberOfTuples()):
        r, g, b = (scalars.GetComponent(i, c) for c in range(3))
        green += 1 if g > r + 20 and g > b + 20 else 0
    return green


# Every tree drawn and tessellated; near finer than far. MaxTessellationDistance beyond the
# farthest tree, so that the level falls with distance over the whole grid.
far = max(distance(p) for p in positions)
rep.MaxTessellationDistance = 1.6 * far
stats = statistics()
instances = stats["instances"]
assert stats["tessellated"], "the forest was not tessellated"
assert len(instances) == blocks and stats["instances_drawn"] == blocks, (
    len(instances), stats["instances_drawn"], blocks)
assert sorted(i["tree"] for i in instances) == sorted(base), "not every tree reached the mapper"
assert sum(s["instances"] for s in stats["sources"]) == blocks and len(stats["sources"]) >= 2
for inst in instances:
    assert inst["primitives"] > 2 * base[inst["tree"]], (
        f"tree {inst['tree']}: {inst['primitives']} primitives from {base[inst['tree']]} base")
assert stats["primitives"] == sum(i["primitives"] for i in instances), stats["primitives"]
assert rep.GetProperty("LastPrimitivesGenerated").GetElement(0) == stats["primitives"]
assert rep.GetProperty("LastDrawTessellated").GetElement(0) == 1
by_tree = {i["tree"]: i for i in instances}
for b in range(blocks):  # the placements reported are the reader's
    tree_id = int(forest.GetPartition(b, 0).GetFieldData().GetArray("ForestTreeId").GetTuple1(0))
    reported = by_tree[tree_id]["position"]
    assert max(abs(r - p) for r, p in zip(reported, positions[b])) < 1e-6, (tree_id, reported)
sources = {}
for b in range(blocks):
    fd = forest.GetPartition(b, 0).GetFieldData()
    tree_id = int(fd.GetArray("ForestTreeId").GetTuple1(0))
    sources.setdefault(int(fd.GetArray("TreeSourceId").GetTuple1(0)), []).append(
        (distance(positions[b]), tree_id))
sources = {k: sorted(v) for k, v in sources.items() if len(v) >= 2}
assert sources, "no source tree with two instances"
for source, members in sources.items():
    near_id, far_id = members[0][1], members[-1][1]
    near, farthest = by_tree[near_id]["primitives"], by_tree[far_id]["primitives"]
    assert near > 1.2 * farthest, f"source {source}: near tree {near}, far tree {farthest}"
    print(f"source {source}: nearest tree {near} primitives, farthest {farthest}")
first = {i["tree"]: i["primitives"] for i in instances}

shot = os.path.join(out_dir, "forest-tessellation.png")
SaveScreenshot(shot, view, ImageResolution=size)
drawn = foreground(shot)
assert len(drawn) > 0.02 * size[0] * size[1], f"only {len(drawn)} pixels show the forest"

# Level 1: every instance exactly its base mesh, through the tessellation stages.
rep.MaxTessellationLevel = 1
stats = statistics()
assert stats["tessellated"] and all(
    i["primitives"] == base[i["tree"]] for i in stats["instances"]), stats["instances"]
rep.MaxTessellationLevel = 16
# Tessellation off: the standard path, one draw per instance, the base triangles.
rep.Tessellation = 0
stats = statistics()
assert not stats["tessellated"] and all(
    i["primitives"] == base[i["tree"]] for i in stats["instances"]), stats["instances"]
rep.Tessellation = 1
assert {i["tree"]: i["primitives"] for i in statistics()["instances"]} == first
print("level 1 and Tessellation off: each instance its base triangles")

# Culling the twigs (level 1) beyond the middle distance thins the far trees only.
near_d = min(distance(p) for p in positions)
rep.LevelCullDistances = [1, 0.5 * (near_d + far)]
culled = {i["tree"]: i["primitives"] for i in statistics()["instances"]}
for source, members in sources.items():
    near_id, far_id = members[0][1], members[-1][1]
    assert culled[near_id] == first[near_id], (source, culled[near_id], first[near_id])
    assert culled[far_id] < first[far_id], (source, culled[far_id], first[far_id])
rep.LevelCullDistances = []
assert {i["tree"]: i["primitives"] for i in statistics()["instances"]} == first
print(f"level 1 culled beyond {0.5 * (near_d + far):.1f}: far trees thinned, near ones kept")

# Where the trees stand: a plain Surface of the remodelled base meshes, each moved by its
# TreePlacement here in Python (not by the plugin).
append = vtkAppendPolyData()
for b in range(blocks):
    tree = forest.GetPartition(b, 0)
    transform = vtkTransform()
    transform.SetMatrix(tree.GetFieldData().GetArray("TreePlacement").GetTuple(0))
    moved = vtkTransformPolyDataFilter()
    moved.SetInputData(tree)
    moved.SetTransform(transform)
    moved.Update()
    append.AddInputData(moved.GetOutput())
append.Update()
placed = PVTrivialProducer()
placed.GetClientSideObject().SetOutput(append.GetOutput())
plain_rep = show(placed, "Surface")
plain_shot = os.path.join(out_dir, "forest-placed-surface.png")
SaveScreenshot(plain_shot, view, ImageResolution=size)
plain = foreground(plain_shot)
Hide(placed, view)
overlap = len(drawn & plain) / len(drawn | plain)
assert overlap > 0.5, f"silhouettes overlap {overlap:.2f} with the placed Surface render"
# ... and not at the source coordinates, where Surface draws the unplaced remodel.
unplaced_rep = show(remodel, "Surface")
unplaced_shot = os.path.join(out_dir, "forest-unplaced-surface.png")
SaveScreenshot(unplaced_shot, view, ImageResolution=size)
unplaced = foreground(unplaced_shot)
Hide(remodel, view)
unplaced_overlap = len(drawn & unplaced) / max(1, len(drawn | unplaced))
assert unplaced_overlap < overlap, (unplaced_overlap, overlap)
print(f"silhouette overlap with the placed Surface: {overlap:.3f} "
      f"(unplaced: {unplaced_overlap:.3f}; {len(drawn)} and {len(plain)} pixels)")

# Leaves: the Mesh and the Leaves grouped, each tree's leaves matched by ForestTreeId.
# ParaView 5.11's Group Datasets refuses collections: each becomes a multiblock first.
group = GroupDatasets(Input=[ConvertToMultiBlock(Input=OutputPort(remodel, port))
                             for port in (0, 2)])
rep = show(group, "Tree Tessellation")
rep.MaxTessellationDistance = 1.6 * far
stats = statistics()
total = sum(leaf_counts.values())
assert stats["tessellated"] and stats["instances_drawn"] == blocks, stats
assert stats["leaves"] == total, f"{stats['leaves']} of {total} leaves drawn"
assert all(i["leaves"] == leaf_counts[i["tree"]] for i in stats["instances"]), stats["instances"]
assert rep.GetProperty("LastDrawnLeaves").GetElement(0) == total
leaf_shot = os.path.join(out_dir, "forest-leaves-on.png")
SaveScreenshot(leaf_shot, view, ImageResolution=size)
green_on = green_pixels(leaf_shot)
assert green_on > 200, f"only {green_on} leaf-green pixels"
rep.Leaves = 0
stats = statistics()
assert stats["leaves"] == 0 and rep.GetProperty("LastDrawnLeaves").GetElement(0) == 0, stats
assert stats["tessellated"] and stats["instances_drawn"] == blocks
off_shot = os.path.join(out_dir, "forest-leaves-off.png")
SaveScreenshot(off_shot, view, ImageResolution=size)
green_off = green_pixels(off_shot)
assert green_off == 0, f"{green_off} green pixels with Leaves off"
print(f"leaves: {total} drawn ({green_on} green pixels), none with Leaves off")

# Tree Wind on the forest: every tree posed (its own gusts) and drawn as a forest at the view's
# time; two times give two pictures.
Hide(group, view)
wind = TreeWind(Input=remodel, WindStrength=3.0)  # noqa: F821
rep = show(wind, "Tree Tessellation")
rep.MaxTessellationDistance = 1.6 * far
frames = []
for time in (2.0, 3.5):
    view.ViewTime = time
    stats = statistics()
    assert stats["tessellated"] and stats["instances_drawn"] == blocks, (time, stats)
    assert rep.GetProperty("LastDrawPosed").GetElement(0) == 1, f"not posed at {time}"
    frame = os.path.join(out_dir, f"forest-wind-{time}.png")
    SaveScreenshot(frame, view, ImageResolution=size)
    frames.append(foreground(frame))
moved = len(frames[0] ^ frames[1])
assert moved > 0.001 * size[0] * size[1], f"times 2 and 3.5 differ by {moved} pixels"
print(f"Tree Wind: the forest posed and tessellated, {moved} pixels move between two times")
print("FOREST REPRESENTATION TEST PASSED")

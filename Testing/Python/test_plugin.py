"""Loads the TreeRemodel plugin in pvbatch and checks the reader and the
skeleton filter on the sample tree against counts taken from the file itself, the
wrapper and weights, Tree Remodel against that chain, and the wind animator's time
steps and poses."""
import re
import sys

from paraview import servermanager
from paraview.simple import GetAnimationScene, GetTimeKeeper, LoadPlugin
from vtkmodules.vtkCommonDataModel import vtkDataObject

plugin_path, sample = sys.argv[1], sys.argv[2]
LoadPlugin(plugin_path, remote=False, ns=globals())

# Independent count: groups named <Level><N> that are not leaves.
groups = set()
leaf = re.compile(r"leaf|leaves|needle|flower|blossom|frond|foliage", re.I)
with open(sample) as f:
    for line in f:
        if line.startswith("g "):
            name = line.split()[1]
            if re.search(r"[A-Za-z_]\d+$", name) and not leaf.search(name):
                groups.add(name)
assert groups, "the sample tree has no branch groups"

reader = XfrogTreeReader(FileName=sample)  # noqa: F821 (made by LoadPlugin)
reader.UpdatePipeline()
branches = servermanager.Fetch(reader)
names = branches.GetFieldData().GetAbstractArray("BranchName")
assert names is not None, "no BranchName field data"
found = {names.GetValue(i) for i in range(names.GetNumberOfValues())}
assert found == groups, f"branches differ: {sorted(found ^ groups)[:5]}"
level = branches.GetCellData().GetArray("Level")
assert level is not None and branches.GetNumberOfCells() > 0

skeleton = TreeSkeleton(Input=reader)  # noqa: F821
skeleton.UpdatePipeline()
bones = servermanager.Fetch(skeleton)
parents = bones.GetFieldData().GetArray("BranchParent")
assert parents.GetNumberOfTuples() == len(groups)
roots = [i for i in range(parents.GetNumberOfTuples()) if parents.GetValue(i) < 0]
assert roots == [0], f"expected one trunk first, got {roots[:5]}"
assert bones.GetNumberOfCells() >= len(groups)
print(f"{len(groups)} branches, {bones.GetNumberOfCells()} bones")

# Wrap and weigh: one mesh, weights summing to one, colourable by a bone's weight.
mesh_filter = TreeBranchWrapper(Input=skeleton)  # noqa: F821
weights_filter = TreeSkinWeights(Input=mesh_filter, SelectedBone=1)  # noqa: F821
weights_filter.UpdatePipeline()
mesh = servermanager.Fetch(weights_filter)
assert mesh.GetNumberOfCells() > 4 * bones.GetNumberOfCells()
w = mesh.GetPointData().GetArray("BoneWeights")
for i in range(0, mesh.GetNumberOfPoints(), 7):
    total = sum(w.GetComponent(i, c) for c in range(4))
    assert abs(total - 1.0) < 1e-5, f"weights of point {i} sum to {total}"
selected = mesh.GetPointData().GetArray("SelectedBoneWeight")
assert selected is not None and selected.GetRange()[1] > 0.0
# The per-face bone lists are derived by the plugin's consumers, stored only on request.
assert mesh.GetFieldData().GetArray("FaceBones") is None
stored = TreeSkinWeights(Input=mesh_filter, StoreFaceBones=1)  # noqa: F821
stored.UpdatePipeline()
stored_mesh = servermanager.Fetch(stored)
offsets = stored_mesh.GetCellData().GetArray("FaceBoneOffset")
assert offsets is not None and offsets.GetNumberOfTuples() == mesh.GetNumberOfCells()
assert stored_mesh.GetFieldData().GetArray("FaceBones").GetNumberOfTuples() >= mesh.GetNumberOfCells()
print(f"mesh: {mesh.GetNumberOfCells()} triangles")
print("MESH TEST PASSED")

# Tree Remodel: the three stages in one filter give the chain's mesh (every array of the
# weights but the SelectedBone one, which the chain above asked for) and its skeleton.
remodel = TreeRemodel(Input=reader)  # noqa: F821
remodel.UpdatePipeline()
one_step = servermanager.Fetch(remodel)
assert one_step.GetNumberOfCells() == mesh.GetNumberOfCells(), (
    f"{one_step.GetNumberOfCells()} triangles, the chain {mesh.GetNumberOfCells()}")
assert one_step.GetNumberOfPoints() == mesh.GetNumberOfPoints()
for data, names in ((lambda m: m.GetPointData(), ["BoneIds", "BoneWeights"]),
                    (lambda m: m.GetCellData(), ["FaceArea", "Level"]),
                    (lambda m: m.GetFieldData(), ["BoneStart", "BoneEnd"])):
    for name in names:
        assert data(one_step).GetArray(name) is not None, f"Tree Remodel has no {name}"
    chain_names = {data(mesh).GetArrayName(i) for i in range(data(mesh).GetNumberOfArrays())}
    own_names = {data(one_step).GetArrayName(i) for i in range(data(one_step).GetNumberOfArrays())}
    assert own_names == chain_names - {"SelectedBoneWeight"}, sorted(own_names ^ chain_names)
a, b = one_step.GetPointData().GetArray("BoneWeights"), w
for i in range(0, mesh.GetNumberOfPoints(), 7):
    assert a.GetTuple(i) == b.GetTuple(i) and one_step.GetPoint(i) == mesh.GetPoint(i), i
remodel_skeleton = remodel.GetClientSideObject().GetOutputDataObject(1)
assert remodel_skeleton.GetNumberOfCells() == bones.GetNumberOfCells()
# Its properties reach the stages: no simplification keeps more bones, as Tree Skeleton does.
remodel.Simplify = 0
remodel.UpdatePipeline()
unsimplified = TreeSkeleton(Input=reader, Simplify=0)  # noqa: F821
unsimplified.UpdatePipeline()
more = remodel.GetClientSideObject().GetOutputDataObject(1).GetNumberOfCells()
assert more == servermanager.Fetch(unsimplified).GetNumberOfCells() > bones.GetNumberOfCells()
print(f"Tree Remodel: {one_step.GetNumberOfCells()} triangles, {more} bones unsimplified")
print("REMODEL TEST PASSED")

# Tree Refinement: the CPU refinement of the chain's mesh for a viewer near the tree gives
# more triangles than the base mesh, level 1 gives the base mesh's count, and a level's
# cull distance drops its faces (the LevelCullDistances pairs reach SetLevelCullDistance).
bounds = mesh.GetBounds()
centre = [0.5 * (bounds[2 * i] + bounds[2 * i + 1]) for i in range(3)]
diagonal = sum((bounds[2 * i + 1] - bounds[2 * i]) ** 2 for i in range(3)) ** 0.5
levels = mesh.GetCellData().GetArray("Level")
top = int(levels.GetRange()[1])
refine = TreeRefinement(Input=weights_filter,  # noqa: F821
                        CameraPosition=[centre[0], centre[1], centre[2] + 0.7 * diagonal])
refine.UpdatePipeline()
fine = servermanager.Fetch(refine)
assert fine.GetNumberOfCells() > 2 * mesh.GetNumberOfCells(), (
    f"{fine.GetNumberOfCells()} refined triangles from {mesh.GetNumberOfCells()}")
for name in ("SourceFaceId", "Level", "BranchId"):
    assert fine.GetCellData().GetArray(name) is not None, f"Tree Refinement has no {name}"
assert fine.GetPointData().GetArray("Normals") is not None, "Tree Refinement has no Normals"
refine.MaxTessellationLevel = 1
refine.UpdatePipeline()
assert servermanager.Fetch(refine).GetNumberOfCells() == mesh.GetNumberOfCells()
refine.MaxTessellationLevel = 16
refine.LevelCullDistances = [str(top), "1e-9"]
refine.UpdatePipeline()
culled = servermanager.Fetch(refine)
top_faces = sum(1 for i in range(mesh.GetNumberOfCells()) if levels.GetValue(i) == top)
culled_levels = culled.GetCellData().GetArray("Level")
assert top_faces > 0 and culled.GetNumberOfCells() < fine.GetNumberOfCells()
assert culled_levels.GetRange()[1] < top, f"level {top} survived its cull distance"
print(f"Tree Refinement: {fine.GetNumberOfCells()} triangles near, "
      f"{culled.GetNumberOfCells()} with level {top} culled")
print("REFINEMENT TEST PASSED")

# Wind (issue 6): the animator reports time steps the animation toolbar plays, and the
# CPU deformer's points move with the requested time.
wind = TreeWind(Input=weights_filter, WindStrength=2.0)  # noqa: F821
wind.UpdatePipelineInformation()
steps = list(wind.TimestepValues)
assert len(steps) == 241, f"{len(steps)} time steps, expected 241"
assert abs(steps[0]) < 1e-12 and abs(steps[-1] - 10.0) < 1e-9, f"steps {steps[:2]} .. {steps[-1:]}"
assert abs(steps[24] - 1.0) < 1e-9, f"step 24 is {steps[24]}, not 1 s"
# Not wind.TimeRange: ParaView's SourceProxy does not forward that attribute name.
time_range = list(wind.GetProperty("TimeRange"))
assert [round(t, 9) for t in time_range] == [0.0, 10.0], f"range {time_range}"
scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
keeper = list(GetTimeKeeper().TimestepValues)
assert len(keeper) == 241, f"the time keeper sees {len(keeper)} steps"

# Fewer steps over another range reach the information properties too.
wind.AnimationTimeRange = [2.0, 4.0]
wind.NumberOfTimeSteps = 5
wind.UpdatePipelineInformation()
assert [round(t, 9) for t in wind.TimestepValues] == [2.0, 2.5, 3.0, 3.5, 4.0], list(
    wind.TimestepValues)

deformer = TreeSkinDeformer(Input=wind)  # noqa: F821


def posed(time):
    """Points (every 5th) of the deformer's output at `time`, and the time the wind
    filter posed at (its output's DATA_TIME_STEP; VTK does not pass that key on to
    the deformer's output)."""
    deformer.UpdatePipeline(time=time)
    out = deformer.GetClientSideObject().GetOutputDataObject(0)
    assert out.GetNumberOfPoints() == mesh.GetNumberOfPoints()
    assert out.GetFieldData().GetArray("BonePose") is None, "BonePose left in the posed mesh"
    poses = wind.GetClientSideObject().GetOutputDataObject(0)
    assert poses.GetFieldData().GetArray("BonePose") is not None, "no BonePose from Tree Wind"
    data_time = poses.GetInformation().Get(vtkDataObject.DATA_TIME_STEP())
    points = out.GetPoints()
    return [points.GetPoint(i) for i in range(0, out.GetNumberOfPoints(), 5)], data_time


def largest_move(a, b):
    return max(max(abs(p[k] - q[k]) for k in range(3)) for p, q in zip(a, b))


bounds = mesh.GetBounds()
size = max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4])
rest = [mesh.GetPoint(i) for i in range(0, mesh.GetNumberOfPoints(), 5)]
at_2, time_2 = posed(2.0)
at_3, time_3 = posed(3.5)
again_2, _ = posed(2.0)
assert abs(time_2 - 2.0) < 1e-12 and abs(time_3 - 3.5) < 1e-12, (time_2, time_3)
assert largest_move(rest, at_2) > 1e-3 * size, "the wind did not move the tree"
assert largest_move(at_2, at_3) > 1e-3 * size, "times 2 and 3.5 give the same pose"
assert largest_move(at_2, again_2) < 1e-6 * size, "the same time gave another pose"
print(f"wind: {len(steps)} steps, largest move {largest_move(at_2, at_3):.4g} of {size:.4g}")
print("WIND TEST PASSED")
print("PLUGIN TEST PASSED")

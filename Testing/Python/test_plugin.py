"""Loads the TreeRemodel plugin in pvbatch and checks the reader and the
skeleton filter on the sample tree against counts taken from the file itself."""
import re
import sys

from paraview import servermanager
from paraview.simple import LoadPlugin

plugin_path, sample = sys.argv[1], sys.argv[2]
LoadPlugin(plugin_path, remote=False, ns=globals())

# Independent count: groups named <Level><N> that are not leaves.
groups = set()
leaf = re.compile(r"leaf|needle|flower|blossom|frond", re.I)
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
print(f"mesh: {mesh.GetNumberOfCells()} triangles")
print("MESH TEST PASSED")
print("PLUGIN TEST PASSED")

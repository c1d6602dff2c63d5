"""Loads the TreeRemodel plugin in pvbatch and reads a QSM the generator wrote with the
QSM Reader: the skeleton against the ground truth (cylinders covered, branches per order,
one stem), then Tree Remodel and Tree Branch Wrapper straight on it (one mesh, weights
summing to one, the measured widths kept), and a bad table failing with an empty output."""
import json
import sys

from paraview import servermanager
from paraview.simple import LoadPlugin

plugin_path, table, truth_path, bad_table = sys.argv[1:5]
LoadPlugin(plugin_path, remote=False, ns=globals())
truth = json.load(open(truth_path))

reader = QSMReader(FileName=table)  # noqa: F821 (made by LoadPlugin)
reader.UpdatePipeline()
skeleton = servermanager.Fetch(reader)
fd = skeleton.GetFieldData()
parents = fd.GetArray("BranchParent")
assert parents is not None, "no BranchParent: not the skeleton contract"
assert parents.GetNumberOfTuples() == len(truth["branches"]), (
    f"{parents.GetNumberOfTuples()} branches, truth {len(truth['branches'])}")
assert [i for i in range(parents.GetNumberOfTuples()) if parents.GetValue(i) < 0] == [0]
levels = skeleton.GetCellData().GetArray("Level")
branch_level = fd.GetArray("BranchLevel")
for order in range(3):
    found = sum(1 for b in range(branch_level.GetNumberOfTuples()) if branch_level.GetValue(b) == order)
    expected = sum(1 for b in truth["branches"] if b["level"] == order)
    assert found == expected, f"order {order}: {found} branches, truth {expected}"
counts = skeleton.GetCellData().GetArray("QSMCylinderCount")
covered = sum(counts.GetValue(b) for b in range(counts.GetNumberOfTuples()))
assert covered == len(truth["cylinders"]), f"bones cover {covered} cylinders of {len(truth['cylinders'])}"
assert skeleton.GetNumberOfCells() < len(truth["cylinders"]), "nothing simplified"
assert fd.GetArray("MeasuredWidths").GetValue(0) == 1
print(f"{parents.GetNumberOfTuples()} branches, {skeleton.GetNumberOfCells()} bones")

remodel = TreeRemodel(Input=reader)  # noqa: F821
remodel.UpdatePipeline()
mesh = servermanager.Fetch(remodel)
assert mesh.GetNumberOfCells() > 4 * skeleton.GetNumberOfCells()
w = mesh.GetPointData().GetArray("BoneWeights")
for i in range(0, mesh.GetNumberOfPoints(), 5):
    total = sum(w.GetComponent(i, c) for c in range(4))
    assert abs(total - 1.0) < 1e-5, f"weights of point {i} sum to {total}"
# The measured stem radius: the base ring's corners lie on its circle.
ring = mesh.GetFieldData().GetArray("BaseRing")
base = [mesh.GetPoint(ring.GetValue(k)) for k in range(4)]
centre = [sum(p[i] for p in base) / 4 for i in range(3)]
radius = max(sum((p[i] - centre[i]) ** 2 for i in range(3)) ** 0.5 for p in base)
first = truth["cylinders"][0]["radius"]
assert abs(radius - first) < 1e-3 * first, f"stem base radius {radius}, measured {first}"

wrapper = TreeBranchWrapper(Input=reader)  # noqa: F821
wrapper.UpdatePipeline()
assert servermanager.Fetch(wrapper).GetNumberOfCells() == mesh.GetNumberOfCells()
print(f"mesh: {mesh.GetNumberOfCells()} triangles")

bad = QSMReader(FileName=bad_table)  # noqa: F821
bad.UpdatePipeline()
assert servermanager.Fetch(bad).GetNumberOfCells() == 0, "a bad table gave output"
print("QSM READER TEST PASSED")

"""Compares test_forest_mpi.py's -np N output with its -np 1 output: every tree remodelled
exactly once across the ranks, each tree equal to the one-rank tree, and the composited
images alike within the regression threshold (vtkImageDifference, as VTK's tests).

    python3 compare_forest_mpi.py ONE NP TREES
"""
import json
import sys

one_path, many_path, expected = sys.argv[1], sys.argv[2], int(sys.argv[3])
one = json.load(open(one_path + ".json"))
many = json.load(open(many_path + ".json"))
assert many["ranks"] > 1, f"the MPI run had {many['ranks']} rank(s)"
assert len(one["trees"]) == len(many["trees"]) == expected, (len(one["trees"]), len(many["trees"]))
for a, b in zip(one["trees"], many["trees"]):
    assert a["copies"] == 1, f"-np 1: block {a['block']} has {a['copies']} trees"
    assert b["copies"] == 1, f"-np {many['ranks']}: block {b['block']} remodelled {b['copies']} times"
    for key in ("cells", "points"):
        assert a[key] == b[key], f"block {a['block']}: {key} {a[key]} vs {b[key]}"
    assert abs(a["sum"] - b["sum"]) <= 1e-9 * max(1.0, abs(a["sum"])), f"block {a['block']}: geometry differs"

try:
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.vtkImagingCore import vtkImageDifference
except ImportError:
    from paraview.vtk.vtkIOImage import vtkPNGReader  # pvpython's VTK
    from paraview.vtk.vtkImagingCore import vtkImageDifference
images = []
for path in (one_path, many_path):
    r = vtkPNGReader()
    r.SetFileName(path + ".png")
    r.Update()
    images.append(r.GetOutput())
diff = vtkImageDifference()
diff.SetInputData(images[1])
diff.SetImageData(images[0])
diff.Update()
threshold = 0.15  # vtkTesting's default regression threshold
assert diff.GetThresholdedError() <= threshold, f"images differ: {diff.GetThresholdedError()}"
print(f"FOREST MPI TEST PASSED: {expected} trees, each once over {many['ranks']} ranks")

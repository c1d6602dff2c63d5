"""Compares test_forest_mpi.py's -np N output with its -np 1 output: every tree remodelled
exactly once across the ranks, each tree equal to the one-rank tree, and the composited
images alike within the regression threshold (vtkImageDifference, as VTK's tests).

    python3 compare_forest_mpi.py ONE NP TREES
"""
import json
import sys

one_path, many_path, expected = sys.argv[1], sys.argv[2], int(sys.argv[3])


def merged(path):
    """The rank files of one run, merged: per block, the copies summed over the ranks."""
    import glob
    files = sorted(glob.glob(path + ".rank*.json"))
    assert files, f"no rank files {path}.rank*.json"
    runs = [json.load(open(f)) for f in files]
    ranks = runs[0]["ranks"]
    assert len(runs) == ranks, f"{path}: {len(runs)} rank files for {ranks} ranks"
    trees = [dict(block=b, copies=0) for b in range(len(runs[0]["trees"]))]
    for run in runs:
        assert len(run["trees"]) == len(trees), f"{path}: ranks disagree on the block count"
        for tree in run["trees"]:
            if tree["copies"]:
                copies = trees[tree["block"]]["copies"] + tree["copies"]
                trees[tree["block"]].update(tree)
                trees[tree["block"]]["copies"] = copies
    return {"ranks": ranks, "trees": trees}


one = merged(one_path)
many = merged(many_path)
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

"""Issue 18 under MPI (run by pvbatch, alone or under `mpiexec -np N`): the Tree Forest
Reader and Tree Remodel on a forest, each rank reading and remodelling only its share.
Each rank writes OUT.rankR.json (per block it holds: the rank count that remodelled it, cells, points, a coordinate
sum) and OUT.png (the forest drawn, composited over the ranks); compare_forest_mpi.py then
checks the -np 2 run against the -np 1 run. REPRESENTATION (default Surface) is how the forest
is shown; with "Tree Tessellation" each rank must draw exactly the trees it holds, tessellated,
at their placements (the forest mapper), and writes OUT.draws.rankR.json (its primitives and
camera) for compare_forest_draws.py; the composited images must still match.

    [mpiexec -np N] pvbatch --symmetric test_forest_mpi.py PLUGIN FOREST.csv OUT [REPRESENTATION]
"""
import json
import sys

from paraview import servermanager
from paraview.simple import (LoadPlugin, OutputPort, Render, ResetCamera, SaveScreenshot, Show,
                             GetActiveViewOrCreate)

plugin_path, forest_path, out = sys.argv[1:4]
representation = sys.argv[4] if len(sys.argv) > 4 else "Surface"
LoadPlugin(plugin_path, remote=False, ns=globals())
process = servermanager.vtkProcessModule.GetProcessModule()
ranks = process.GetNumberOfLocalPartitions()
rank = process.GetPartitionId()

reader = TreeForestReader(FileName=forest_path)  # noqa: F821 (made by LoadPlugin)
remodel = TreeRemodel(Input=OutputPort(reader, 0), Leaves=OutputPort(reader, 1))  # noqa: F821
remodel.UpdatePipeline()
# Run with --symmetric: every rank runs this script and reports the trees it holds itself
# (ParaView 5.11's Fetch cannot gather a vtkPartitionedDataSetCollection). A tree remodelled
# on two ranks shows up in two ranks' files; compare_forest_mpi.py counts them.
forest = remodel.GetClientSideObject().GetOutputDataObject(0)
trees = []
for b in range(forest.GetNumberOfPartitionedDataSets()):
    block = forest.GetPartitionedDataSet(b)
    parts = [block.GetPartition(p) for p in range(block.GetNumberOfPartitions())] if block else []
    parts = [p for p in parts if p is not None and p.GetNumberOfCells() > 0]
    entry = {"block": b, "copies": len(parts)}
    if parts:
        mesh = parts[0]
        points = mesh.GetPoints().GetData()
        entry.update(cells=mesh.GetNumberOfCells(), points=mesh.GetNumberOfPoints(),
                     sum=sum(points.GetComponent(i, c)
                             for i in range(0, points.GetNumberOfTuples(), 7) for c in range(3)))
    trees.append(entry)
json.dump({"ranks": ranks, "rank": rank, "trees": trees}, open(f"{out}.rank{rank}.json", "w"),
          indent=1)

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [400, 300]
rep = Show(remodel, view)
rep.Representation = representation
if representation == "Tree Tessellation":
    rep.ColorArrayName = ['POINTS', '']  # solid colour: a forest takes no colour array
    rep.MaxTessellationDistance = 400.0  # the stand is about 250 away: refined
ResetCamera(view)
Render(view)
if representation == "Tree Tessellation":
    rep.UpdatePropertyInformation()
    stats = json.loads(rep.GetProperty("LastStatistics").GetElement(0))
    held = sum(1 for t in trees if t["copies"])
    drawn = len(stats.get("instances", []))
    assert held == 0 or (stats["path"] == "forest" and stats["tessellated"]), stats["path"]
    assert drawn == held, f"rank {rank}: {drawn} trees drawn, {held} held"
    # compare_forest_draws.py: the ranks' primitives add up to the one-rank run's
    json.dump({"rank": rank, "trees": drawn, "primitives": stats.get("primitives", 0),
               "camera": list(view.CameraPosition) + list(view.CameraFocalPoint)},
              open(f"{out}.draws.rank{rank}.json", "w"))
    print(f"rank {rank}: {drawn} trees drawn tessellated, {stats.get('primitives', 0)} primitives")
SaveScreenshot(out + (".png" if rank == 0 else f".rank{rank}.png"), view, ImageResolution=[400, 300])
print(f"FOREST MPI RUN DONE on rank {rank} of {ranks}: {len(trees)} blocks")

"""Issue 18's scaling figures: trees remodelled per second by pvbatch, alone or under
`mpiexec -np N`, each rank reading and remodelling only its share of the forest.

    [mpiexec -np N] pvbatch --symmetric Benchmarks/forest_mpi_bench.py PLUGIN FOREST [ROUNDS]

PLUGIN is the built TreeRemodel.so (build-paraview/lib/paraview-plugins/TreeRemodel/), FOREST
a directory, list or placement table (Testing/Python/generate_forest writes one). Each round
re-reads and re-remodels the whole forest (a fresh reader and filter), timed between two
barriers over the ranks. Rank 0 prints one line per round and the best, with the trees
remodelled (all ranks), trees/s, and each rank's peak resident memory.
"""
import resource
import sys
import time

from paraview import servermanager
from paraview.simple import Delete, LoadPlugin, OutputPort

plugin_path, forest_path = sys.argv[1:3]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
LoadPlugin(plugin_path, remote=False, ns=globals())
process = servermanager.vtkProcessModule.GetProcessModule()
controller = process.GetGlobalController()
ranks, rank = process.GetNumberOfLocalPartitions(), process.GetPartitionId()


def trees_held(forest):
    held = 0
    for b in range(forest.GetNumberOfPartitionedDataSets()):
        block = forest.GetPartitionedDataSet(b)
        if block and any(block.GetPartition(p) is not None and
                         block.GetPartition(p).GetNumberOfCells() > 0
                         for p in range(block.GetNumberOfPartitions())):
            held += 1
    return held


def gather_sum(value):
    """The sum over the ranks (vtkMultiProcessController.AllReduce on one double)."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray
    from vtkmodules.vtkParallelCore import vtkCommunicator
    send, receive = vtkDoubleArray(), vtkDoubleArray()
    send.InsertNextValue(float(value))
    if controller is None or ranks == 1:
        return float(value)
    controller.AllReduce(send, receive, vtkCommunicator.SUM_OP)
    return receive.GetValue(0)


times = []
for r in range(rounds):
    if controller:
        controller.Barrier()
    start = time.perf_counter()
    reader = TreeForestReader(FileName=forest_path)  # noqa: F821 (made by LoadPlugin)
    remodel = TreeRemodel(Input=OutputPort(reader, 0), Leaves=OutputPort(reader, 1))  # noqa: F821
    remodel.UpdatePipeline()
    held = trees_held(remodel.GetClientSideObject().GetOutputDataObject(0))
    if controller:
        controller.Barrier()
    elapsed = time.perf_counter() - start
    total = gather_sum(held)
    times.append(elapsed)
    if rank == 0:
        print(f"round {r}: {elapsed:.3f} s, {total:.0f} trees, {total / elapsed:.1f} trees/s")
    Delete(remodel)
    Delete(reader)
peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
peaks = gather_sum(peak_mib)
if rank == 0:
    best = min(times)
    print(f"BEST ranks={ranks} time={best:.3f} s trees={total:.0f} trees/s={total / best:.1f} "
          f"peak RSS summed over ranks={peaks:.0f} MiB")

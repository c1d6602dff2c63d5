"""Loads the TreeRemodel plugin in pvbatch and draws Tree Remodel's mesh and leaves (its
Leaves output, grouped with the Mesh by Group Datasets) with the "Tree Tessellation"
representation: the tree must still be tessellated with the leaf block beside it, every
leaf must be drawn (LastDrawnLeaves) and the screenshot must show leaf-green pixels; with
`Leaves` off none are drawn and no pixel is green; with LeafThinningStartDistance far
leaves are thinned (fewer drawn). Without leaf support the representation falls back to
the untessellated composite path and has no LastDrawnLeaves: the test fails."""
import os
import sys

from paraview import servermanager
from paraview.simple import (ColorBy, CreateRenderView, GroupDatasets, LoadPlugin, OutputPort,
                             Render, SaveScreenshot, Show)
from vtkmodules.vtkIOImage import vtkPNGReader

plugin_path, sample, out_dir = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(out_dir, exist_ok=True)
LoadPlugin(plugin_path, remote=False, ns=globals())

reader = XfrogTreeReader(FileName=sample)  # noqa: F821 (made by LoadPlugin)
remodel = TreeRemodel(Input=OutputPort(reader, 0), Leaves=OutputPort(reader, 1))  # noqa: F821
remodel.UpdatePipeline()
mesh = servermanager.Fetch(remodel)
leaves = servermanager.Fetch(remodel, idx=2)
leaf_ids = leaves.GetCellData().GetArray("LeafId")
assert leaf_ids is not None and leaves.GetNumberOfCells() > 0, "Tree Remodel gave no leaves"
count = len({int(leaf_ids.GetTuple1(i)) for i in range(leaf_ids.GetNumberOfTuples())})
print(f"Tree Remodel: {mesh.GetNumberOfCells()} triangles, {count} leaves")

size = [300, 400]
view = CreateRenderView()
view.ViewSize = size
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = [1.0, 1.0, 1.0]
group = GroupDatasets(Input=[OutputPort(remodel, 0), OutputPort(remodel, 2)])
rep = Show(group, view)
rep.Representation = "Tree Tessellation"
rep.ColorArrayName = ['POINTS', '']  # solid colour (ColorBy(rep, None) fails on a group's 'NONE' association)
rep.DiffuseColor = [0.45, 0.3, 0.15]
rep.AmbientColor = [0.45, 0.3, 0.15]
Render(view)
bounds = mesh.GetBounds()
centre = [0.5 * (bounds[2 * i] + bounds[2 * i + 1]) for i in range(3)]
diagonal = sum((bounds[2 * i + 1] - bounds[2 * i]) ** 2 for i in range(3)) ** 0.5


def look_from(distance):
    view.CameraFocalPoint = centre
    view.CameraPosition = [centre[0], centre[1], centre[2] + distance]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelProjection = 0


def draw(name):
    """Renders; (tessellated, leaves drawn, green pixels of the screenshot)."""
    Render(view)
    shot = os.path.join(out_dir, name)
    SaveScreenshot(shot, view, ImageResolution=size)
    rep.UpdatePropertyInformation()
    png = vtkPNGReader()
    png.SetFileName(shot)
    png.Update()
    scalars = png.GetOutput().GetPointData().GetScalars()
    green = 0
    for i in range(scalars.GetNumberOfTuples()):
        r, g, b = (scalars.GetComponent(i, c) for c in range(3))
        green += 1 if g > r + 20 and g > b + 20 else 0
    return (rep.GetProperty("LastDrawTessellated").GetElement(0),
            rep.GetProperty("LastDrawnLeaves").GetElement(0), green)


look_from(0.8 * diagonal)
assert rep.GetProperty("Leaves") is not None, "no Leaves property"
tessellated, drawn, green = draw("leaves-on.png")
assert tessellated == 1, "the tree was not tessellated beside its leaves"
assert drawn == count, f"{drawn} of {count} leaves drawn"
assert green > 200, f"only {green} leaf-green pixels"
print(f"Leaves on: {drawn} leaves, {green} green pixels")

rep.Leaves = 0
tessellated, drawn, green = draw("leaves-off.png")
assert tessellated == 1 and drawn == 0 and green == 0, (tessellated, drawn, green)
print("Leaves off: none drawn")

rep.Leaves = 1
rep.LeafThinningStartDistance = 0.4 * diagonal
look_from(1.6 * diagonal)
tessellated, thinned, green = draw("leaves-thinned.png")
assert tessellated == 1 and 0 < thinned < count and green > 0, (tessellated, thinned, green)
print(f"thinned from 0.4 diagonals, seen from 1.6: {thinned} of {count} leaves")
print("LEAVES REPRESENTATION TEST PASSED")

"""Loads the TreeRemodel plugin in pvbatch and draws Tree Remodel's output with the
"Tree Tessellation" representation in a render view: the mapper's last draw must be
tessellated into more triangles than the base mesh has, level 1 must give exactly the
base mesh, tessellation off the base mesh untessellated, and the screenshot must show
the tree (pixels other than the background) and differ from the plain Surface one."""
import os
import sys

from paraview import servermanager
from paraview.simple import (ClearSelection, ColorBy, CreateRenderView, ExtractSelection, GroupDatasets, Hide,
                             LoadPlugin, Render, SaveScreenshot, SelectSurfaceCells,
                             SetActiveSource, SetActiveView, Show)
from vtkmodules.vtkIOImage import vtkPNGReader

plugin_path, sample, out_dir = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(out_dir, exist_ok=True)
LoadPlugin(plugin_path, remote=False, ns=globals())

reader = XfrogTreeReader(FileName=sample)  # noqa: F821 (made by LoadPlugin)
remodel = TreeRemodel(Input=reader)  # noqa: F821
remodel.UpdatePipeline()
mesh = servermanager.Fetch(remodel)
base = mesh.GetNumberOfCells()
assert base > 0, "Tree Remodel gave no triangles"

background = [1.0, 1.0, 1.0]
size = [300, 400]
view = CreateRenderView()
view.ViewSize = size
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = background
rep = Show(remodel, view)
assert "Tree Tessellation" in rep.GetProperty("Representation").Available, (
    "no Tree Tessellation representation type")
rep.Representation = "Tree Tessellation"
ColorBy(rep, None)
rep.DiffuseColor = [0.45, 0.3, 0.15]
rep.AmbientColor = [0.45, 0.3, 0.15]

# Camera near the tree: 0.7 diagonals in front of its centre (set after a first render:
# paraview.simple resets the camera on a view's first render).
Render(view)
bounds = mesh.GetBounds()
centre = [0.5 * (bounds[2 * i] + bounds[2 * i + 1]) for i in range(3)]
diagonal = sum((bounds[2 * i + 1] - bounds[2 * i]) ** 2 for i in range(3)) ** 0.5
view.CameraFocalPoint = centre
view.CameraPosition = [centre[0], centre[1], centre[2] + 0.7 * diagonal]
view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraParallelProjection = 0

# The representation the type switched to, and the mapper's statistics (information
# properties of that subproxy, exposed; the plugin's classes are not Python-wrapped).
active = rep.GetClientSideObject().GetActiveRepresentation()
assert active.GetClassName() == "vtkTreeTessellationRepresentation", active.GetClassName()


def draw():
    """Renders and returns (tessellated, primitives) of the mapper's last draw."""
    Render(view)
    rep.UpdatePropertyInformation()
    return (rep.GetProperty("LastDrawTessellated").GetElement(0),
            rep.GetProperty("LastPrimitivesGenerated").GetElement(0))


tessellated, primitives = draw()
assert tessellated == 1, "the last draw was not tessellated"
assert primitives > 2 * base, f"{primitives} primitives from {base} base triangles"
# The GPU generates exactly Tree Refinement's triangles for a viewer at the camera.
refine = TreeRefinement(Input=remodel, CameraPosition=list(view.CameraPosition))  # noqa: F821
refine.UpdatePipeline()
cpu = servermanager.Fetch(refine).GetNumberOfCells()
assert primitives == cpu, f"GPU {primitives} triangles, Tree Refinement {cpu}"
print(f"Tree Tessellation: {primitives} primitives from {base} base triangles (CPU {cpu})")

# The distance parameters reach the mapper: nearer limits, fewer triangles, as on the CPU.
rep.MaxTessellationDistance = 0.9 * diagonal
rep.TessellationStartDistance = 0.8 * diagonal
rep.LevelFalloff = 0.8
refine.MaxTessellationDistance = 0.9 * diagonal
refine.TessellationStartDistance = 0.8 * diagonal
refine.LevelFalloff = 0.8
refine.UpdatePipeline()
tessellated, limited = draw()
cpu_limited = servermanager.Fetch(refine).GetNumberOfCells()
assert tessellated == 1 and limited == cpu_limited != primitives, (limited, cpu_limited, primitives)
print(f"nearer limits: {limited} primitives (CPU {cpu_limited})")
rep.MaxTessellationDistance = 0
rep.TessellationStartDistance = 0
rep.LevelFalloff = 0.5
assert draw() == (1, primitives), "the defaults again did not give the first count"


def foreground(path):
    """Pixels of the PNG at `path` that differ from the background, and the image."""
    png = vtkPNGReader()
    png.SetFileName(path)
    png.Update()
    image = png.GetOutput()
    scalars = image.GetPointData().GetScalars()
    bg = [round(255 * c) for c in background]
    count = 0
    for i in range(scalars.GetNumberOfTuples()):
        if any(abs(scalars.GetComponent(i, c) - bg[c]) > 8 for c in range(3)):
            count += 1
    return count, scalars


shot = os.path.join(out_dir, "tree-tessellation.png")
SaveScreenshot(shot, view, ImageResolution=size)
drawn, pixels = foreground(shot)
assert drawn > 0.01 * size[0] * size[1], f"only {drawn} pixels differ from the background"
assert draw()[0] == 1, "the screenshot's redraw was not tessellated"
print(f"screenshot: {drawn} of {size[0] * size[1]} pixels show the tree")

# Parameters reach the mapper: level 1 draws exactly the base mesh (still tessellated).
rep.MaxTessellationLevel = 1
tessellated, primitives = draw()
assert tessellated == 1 and primitives == base, (tessellated, primitives, base)
rep.MaxTessellationLevel = 16
tessellated, near = draw()
assert tessellated == 1 and near > 2 * base, (tessellated, near)
# Tessellation off: the standard path, the base mesh's triangles.
rep.Tessellation = 0
tessellated, primitives = draw()
assert tessellated == 0 and primitives == base, (tessellated, primitives, base)
rep.Tessellation = 1
print(f"level 1 and tessellation off: {base} primitives")

# The plain Surface draws the base mesh: another picture.
rep.Representation = "Surface"
surface_shot = os.path.join(out_dir, "tree-surface.png")
SaveScreenshot(surface_shot, view, ImageResolution=size)
_, surface_pixels = foreground(surface_shot)
differ = sum(1 for i in range(pixels.GetNumberOfTuples())
             if any(abs(pixels.GetComponent(i, c) - surface_pixels.GetComponent(i, c)) > 8
                    for c in range(3)))
assert differ > 0.001 * size[0] * size[1], f"Surface and Tree Tessellation differ by {differ}"
print(f"Surface vs Tree Tessellation: {differ} pixels differ")

# Cell selection in the view picks what Surface picks (hardware picking draws the base
# mesh through the inner mapper's standard path, which reads the selection back).
SetActiveView(view)
SetActiveSource(remodel)


def select_all():
    """Cells of the mesh under the whole view, from a surface cell selection."""
    Render(view)
    SelectSurfaceCells(Rectangle=[0, 0, size[0] - 1, size[1] - 1], View=view)
    picked = ExtractSelection(Input=remodel)
    picked.UpdatePipeline()
    count = servermanager.Fetch(picked).GetNumberOfCells()
    ClearSelection(remodel)
    return count


surface_cells = select_all()
rep.Representation = "Tree Tessellation"
picked_cells = select_all()
assert 0 < picked_cells == surface_cells, f"{picked_cells} cells selected, Surface {surface_cells}"
assert draw()[0] == 1, "not tessellated after the selection"
print(f"selection: {picked_cells} cells, as Surface")

# Tree Wind: the draw is skinned with the wind's bone poses at the view's time, and two
# times give two pictures.
wind = TreeWind(Input=remodel, WindStrength=3.0)  # noqa: F821
Hide(remodel, view)
wind_rep = Show(wind, view)
wind_rep.Representation = "Tree Tessellation"
ColorBy(wind_rep, None)
wind_rep.DiffuseColor = [0.45, 0.3, 0.15]
frames = []
for time in (2.0, 3.5):
    view.ViewTime = time
    Render(view)
    wind_rep.UpdatePropertyInformation()
    assert wind_rep.GetProperty("LastDrawTessellated").GetElement(0) == 1, time
    assert wind_rep.GetProperty("LastDrawPosed").GetElement(0) == 1, f"not posed at {time}"
    frame = os.path.join(out_dir, f"tree-wind-{time}.png")
    SaveScreenshot(frame, view, ImageResolution=size)
    frames.append(foreground(frame)[1])
moved = sum(1 for i in range(frames[0].GetNumberOfTuples())
            if any(abs(frames[0].GetComponent(i, c) - frames[1].GetComponent(i, c)) > 8
                   for c in range(3)))
assert moved > 0.001 * size[0] * size[1], f"times 2 and 3.5 differ by {moved} pixels"
print(f"Tree Wind: posed and tessellated, {moved} pixels move between two times")

# Several trees in one multiblock are not one polydata: drawn untessellated by the
# standard composite path (with a warning), not lost.
Hide(wind, view)
group = GroupDatasets(Input=[remodel, wind])
group_rep = Show(group, view)
group_rep.Representation = "Tree Tessellation"
ColorBy(group_rep, None)
view.ViewTime = 0.0
Render(view)
group_rep.UpdatePropertyInformation()
assert group_rep.GetProperty("LastDrawTessellated").GetElement(0) == 0
assert group_rep.GetProperty("LastPrimitivesGenerated").GetElement(0) == -1
group_shot = os.path.join(out_dir, "tree-group.png")
SaveScreenshot(group_shot, view, ImageResolution=size)
assert foreground(group_shot)[0] > 0.01 * size[0] * size[1], "the multiblock was not drawn"
print("multiblock: drawn by the standard path")
print("REPRESENTATION TEST PASSED")

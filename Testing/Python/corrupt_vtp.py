"""Writes a corrupted copy of a remodelled tree (.vtp) for the CLI's hostile-input tests:
  corrupt_vtp.py IN.vtp OUT.vtp connectivity VALUE   (the first triangle's first point id)
  corrupt_vtp.py IN.vtp OUT.vtp boneids VALUE        (point 0's first BoneIds entry)
  corrupt_vtp.py IN.vtp OUT.vtp boneparent           (bone 1's parent is bone 1: a cycle)
  corrupt_vtp.py IN.vtp OUT.vtp leafbone VALUE       (leaf cell 0's LeafBone)"""
import sys

from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLPolyDataWriter

source, target, what = sys.argv[1], sys.argv[2], sys.argv[3]
reader = vtkXMLPolyDataReader()
reader.SetFileName(source)
reader.Update()
mesh = reader.GetOutput()
if what == "connectivity":
    mesh.GetPolys().GetConnectivityArray().SetValue(0, int(sys.argv[4]))
elif what == "boneids":
    mesh.GetPointData().GetArray("BoneIds").SetComponent(0, 0, float(sys.argv[4]))
elif what == "leafbone":
    mesh.GetCellData().GetArray("LeafBone").SetComponent(0, 0, float(sys.argv[4]))
elif what == "boneparent":
    mesh.GetFieldData().GetArray("BoneParent").SetComponent(1, 0, 1)
else:
    sys.exit(f"unknown corruption {what}")
writer = vtkXMLPolyDataWriter()
writer.SetFileName(target)
writer.SetInputData(mesh)
if not writer.Write():
    sys.exit("cannot write " + target)

"""Saves Tree Remodel's mesh of the sample tree as .glb through the plugin's Tree glTF 2.0
writer (File > Save Data, here SaveData) and checks the file: the glb header (magic,
version 2, length), its JSON chunk (asset 2.0, one skin with joints, a mesh whose
primitive has JOINTS_0/WEIGHTS_0, the Wind animation asked for) and its binary chunk's
size. Usage: pvbatch test_gltf_writer.py PLUGIN SAMPLE TEMP_DIR"""
import json
import os
import struct
import sys

from paraview import servermanager
from paraview.simple import LoadPlugin, SaveData

plugin_path, sample, temp = sys.argv[1], sys.argv[2], sys.argv[3]
LoadPlugin(plugin_path, remote=False, ns=globals())
# The plugin's writers join the factory (the plugin manager's event does it too; harmless).
servermanager.vtkSMProxyManager.GetProxyManager().GetWriterFactory().UpdateAvailableWriters()
os.makedirs(temp, exist_ok=True)
out = os.path.join(temp, "pv-sample-tree.glb")
if os.path.exists(out):
    os.remove(out)

reader = XfrogTreeReader(FileName=sample)  # noqa: F821 (made by LoadPlugin)
remodel = TreeRemodel(Input=reader)  # noqa: F821
remodel.UpdatePipeline()
SaveData(out, proxy=remodel, AnimationDuration=1.0, FramesPerSecond=8.0)
assert os.path.isfile(out), f"SaveData wrote no {out}"

data = open(out, "rb").read()
magic, version, length = struct.unpack_from("<4sII", data, 0)
assert magic == b"glTF", f"magic {magic!r}"
assert version == 2, f"glb version {version}"
assert length == len(data), f"header length {length}, file {len(data)}"
json_length, json_type = struct.unpack_from("<II", data, 12)
assert json_type == 0x4E4F534A, f"first chunk type {json_type:#x}, not JSON"
gltf = json.loads(data[20:20 + json_length].decode("utf-8"))
assert gltf["asset"]["version"] == "2.0"
skins = gltf.get("skins", [])
assert len(skins) == 1 and len(skins[0]["joints"]) > 10, f"skins: {skins[:1]}"
primitive = gltf["meshes"][0]["primitives"][0]
for attribute in ("POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"):
    assert attribute in primitive["attributes"], f"no {attribute}"
animations = gltf.get("animations", [])
assert len(animations) == 1 and animations[0]["name"] == "Wind", "no wind clip"
bin_offset = 20 + json_length
bin_length, bin_type = struct.unpack_from("<II", data, bin_offset)
assert bin_type == 0x004E4942, f"second chunk type {bin_type:#x}, not BIN"
assert bin_length >= gltf["buffers"][0]["byteLength"]
print(f"{len(skins[0]['joints'])} joints, {len(data)} bytes")
print("GLTF WRITER TEST PASSED")

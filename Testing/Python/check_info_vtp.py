# `tree-remodel info` of remodel's three .vtp outputs (CLI.InfoVtp): each is recognised for
# what it is and agrees with the others and with the .obj it came from.
#   python3 check_info_vtp.py SKELETON.json MESH.json LEAVES.json OBJ.json
import json, sys
skeleton, mesh, leaves, obj = (json.load(open(p)) for p in sys.argv[1:5])
def check(ok, what):
  if not ok:
    sys.exit("FAIL: " + what)
check(skeleton["kind"] == "skeleton" and mesh["kind"] == "mesh" and leaves["kind"] == "leaves",
      "kinds: %s %s %s" % (skeleton["kind"], mesh["kind"], leaves["kind"]))
check(skeleton["branches"] == obj["branches"], "skeleton branches %s, the .obj has %s" % (skeleton["branches"], obj["branches"]))
check(skeleton["bones"] > skeleton["branches"], "a branch has at least one bone")
check(mesh["bones"] == skeleton["bones"] == leaves["bones"], "bones: skeleton %s, mesh %s, leaves %s" % (skeleton["bones"], mesh["bones"], leaves["bones"]))
check(mesh["levels"] == skeleton["levels"] == len(obj["levels"]), "levels: mesh %s, skeleton %s, .obj %s" % (mesh["levels"], skeleton["levels"], len(obj["levels"])))
check(leaves["leaves"] == obj["leaves"], "leaves %s, the .obj has %s" % (leaves["leaves"], obj["leaves"]))
check(mesh["triangles"] == mesh["cells"] > 0 and mesh["posed"] is False, "mesh triangles/posed")
check(skeleton["trees"] == 1, "one tree")
print("ok")

# Animated against still, with leaves (docs/benchmarks.md, issue 16): `render --distance D`
# (still, and posed with --time 1) and `tree-viewer --offscreen --still` (still, in the same
# harness as the animated frames: overlay, clipping range, frame loop) against
# `tree-viewer --offscreen` (animated), alternating, 3 rounds, medians of frames/s.
#   python3 Benchmarks/leaves_animated.py BUILD [sample] [generated]  [--before OLD_VIEWER]
#     [--papers 45.5,66.5] (only these paper distances) [--rounds N] (default 3)
# "generated" needs big.vtp and big-leaves.vtp in the current folder:
#   BUILD/bin/tree-remodel generate big.obj --branches 11000 --levels 3 --leaves --seed 2011
#   BUILD/bin/tree-remodel remodel big.obj --mesh big.vtp --leaves big-leaves.vtp
# --before: a copy of an older build's tree-viewer; with shared libraries, copy BUILD/lib too and
# give a script that runs the copy with LD_LIBRARY_PATH on that lib folder (RUNPATH yields to it).
import json, subprocess, sys, statistics, os
args = sys.argv[1:]
OLD = None
if "--before" in args:
  OLD = args[args.index("--before") + 1]
  del args[args.index("--before"):args.index("--before") + 2]
PAPERS = None
if "--papers" in args:
  PAPERS = [float(x) for x in args[args.index("--papers") + 1].split(",")]
  del args[args.index("--papers"):args.index("--papers") + 2]
ROUNDS = 3
if "--rounds" in args:
  ROUNDS = int(args[args.index("--rounds") + 1])
  del args[args.index("--rounds"):args.index("--rounds") + 2]
B = os.path.abspath(args[0]) + "/bin"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
S = ROOT + "/Testing/Data/sample-tree.obj"
H = ["bash", ROOT + "/scripts/run-headless.sh"]
trees = {
  "sample": dict(file=[S], cull=["--cull", "3=2d", "--cull", "2=3d"],
                 dists=[(13.5, 13.53, 30), (25, 25.06, 60), (45.5, 45.62, 300), (66.5, 66.67, 1000)]),
  "generated": dict(file=["big.vtp", "--leaves", "big-leaves.vtp"],
                    cull=["--cull", "2=2d", "--cull", "1=3d"],
                    dists=[(13.5, 18.43, 4), (25, 34.13, 4), (45.5, 62.12, 40), (66.5, 90.79, 500)]),
}
only = args[1:] or list(trees)
def run(cmd):
  out = subprocess.run(H + cmd, capture_output=True, text=True)
  if out.returncode != 0:
    print("FAILED", cmd, out.stderr[-500:], flush=True); return None
  return json.loads(out.stdout[out.stdout.index("{"):])
results = {}
for rnd in range(ROUNDS):
  print("round", rnd, "uptime:", open("/proc/loadavg").read().strip(), flush=True)
  for name in only:
    t = trees[name]
    dists = [x for x in t["dists"] if PAPERS is None or x[0] in PAPERS]
    for paper, d, n in (dists if rnd % 2 == 0 else list(reversed(dists))):
      viewer = ["--offscreen", "--frames", str(n + 1), "--size", "400x500", "--distance", str(d),
                "--max-level", "64"] + t["cull"] + ["--leaf-thinning", "1d", "--json"]
      modes = [("still", [B + "/tree-remodel", "render"] + t["file"] + ["--distance", str(d), "--size", "400x500", "--frames", str(n), "--json"]),
               ("animated", [B + "/tree-viewer"] + t["file"] + viewer),
               ("viewer-still", [B + "/tree-viewer"] + t["file"] + viewer + ["--still"])]
      if OLD:
        modes.append(("before", [OLD] + t["file"] + viewer))
      if name == "sample":
        modes.append(("posed", modes[0][1] + ["--time", "1"]))
        modes.append(("animated-noleaves", modes[1][1] + ["--no-leaves"]))
      if rnd % 2 == 1:
        modes.reverse()
      for mode, cmd in modes:
        j = run(cmd)
        if j is None: continue
        r = results.setdefault(f"{name} {paper} {mode}", [])
        r.append((j["fps"], j.get("leaves"), j.get("primitives")))
        print(name, paper, mode, round(j["fps"], 2), j.get("leaves"), j.get("primitives"), flush=True)
print("end uptime:", open("/proc/loadavg").read().strip())
print("MEDIANS")
for k, v in results.items():
  print(k, round(statistics.median(x[0] for x in v), 3), [round(x[0], 2) for x in v], v[-1][1:])

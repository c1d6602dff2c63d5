# `render` still frames/s of two builds at the four Table 1 distances, alternating, medians
# (docs/benchmarks.md: the mapper split, the primitives query). Run from a folder holding
# big.vtp and big-leaves.vtp (see leaves_animated.py's header for how to make them):
#   python3 Benchmarks/render_two_builds.py BEFORE/bin/tree-remodel AFTER/bin/tree-remodel [ROUNDS]
import json, os, statistics, subprocess, sys
if len(sys.argv) < 3:
  sys.exit(__doc__ or "usage: render_two_builds.py BEFORE_CLI AFTER_CLI [ROUNDS]")
builds = {"before": sys.argv[1], "after": sys.argv[2]}
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
H = ["bash", ROOT + "/scripts/run-headless.sh"]
S = ROOT + "/Testing/Data/sample-tree.obj"
cases = [("sample", [S], d, n) for d, n in ((13.53, 20), (25.06, 40), (45.62, 200), (66.67, 1000))] + \
        [("generated", ["big.vtp", "--leaves", "big-leaves.vtp"], d, n) for d, n in ((34.13, 3), (62.12, 30), (90.79, 500))]
res = {}
for r in range(rounds):
  print("round", r, open("/proc/loadavg").read().strip(), flush=True)
  order = list(builds) if r % 2 == 0 else list(reversed(builds))
  for tree, f, d, n in cases:
    for b in order:
      out = subprocess.run(H + [builds[b], "render"] + f + ["--distance", str(d), "--size", "400x500", "--frames", str(n), "--json"], capture_output=True, text=True)
      if out.returncode != 0:
        sys.exit("failed: %s %s\n%s" % (b, tree, out.stderr[-500:]))
      j = json.loads(out.stdout[out.stdout.index("{"):])
      res.setdefault((tree, d, b), []).append((j["fps"], j.get("primitives")))
      print(tree, d, b, j["fps"], j.get("primitives"), flush=True)
print("MEDIANS (after / before)")
for tree, f, d, n in cases:
  bf = statistics.median(x[0] for x in res[(tree, d, "before")])
  af = statistics.median(x[0] for x in res[(tree, d, "after")])
  print(tree, d, "before %.2f after %.2f ratio %.3f" % (bf, af, af / bf), "primitives",
        res[(tree, d, "before")][0][1], res[(tree, d, "after")][0][1])

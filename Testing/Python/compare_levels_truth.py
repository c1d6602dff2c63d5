"""Checks `tree-remodel info --json` of a generated file against the generator's ground truth
by level index (files without branch groups name their levels Trunk, Level1, ...):
branches per level and leaves."""
import json
import sys

info = json.load(open(sys.argv[1]))
truth = json.load(open(sys.argv[2]))
errors = []
if info["branches"] != len(truth["branches"]):
    errors.append(f"branches {info['branches']} != truth {len(truth['branches'])}")
for i, level in enumerate(info["levels"]):
    expected = sum(1 for b in truth["branches"] if b["level"] == i)
    if level["branches"] != expected:
        errors.append(f"level {i} ({level['name']}): {level['branches']} branches != {expected}")
if info["leaves"] != truth["leaves"]:
    errors.append(f"leaves {info['leaves']} != truth {truth['leaves']}")
if errors:
    print("\n".join(errors))
    sys.exit(1)
print("levels match ground truth:", [level["branches"] for level in info["levels"]])

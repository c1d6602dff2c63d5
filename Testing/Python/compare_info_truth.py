"""Checks `tree-remodel info --json` against the generator's ground truth."""
import json
import sys

info = json.load(open(sys.argv[1]))
truth = json.load(open(sys.argv[2]))
errors = []
if info["branches"] != len(truth["branches"]):
    errors.append(f"branches {info['branches']} != truth {len(truth['branches'])}")
names = [level["name"] for level in info["levels"]]
if names != truth["levels"]:
    errors.append(f"level order {names} != truth {truth['levels']}")
for i, level in enumerate(info["levels"]):
    expected = sum(1 for b in truth["branches"] if b["level"] == i)
    if level["branches"] != expected:
        errors.append(f"level {level['name']}: {level['branches']} branches != {expected}")
sections = sum(b["sections"] for b in truth["branches"])
if info["crossSections"] != sections:
    errors.append(f"cross-sections {info['crossSections']} != truth {sections}")
if info["leaves"] != truth["leaves"]:
    errors.append(f"leaves {info['leaves']} != truth {truth['leaves']}")
if errors:
    print("\n".join(errors))
    sys.exit(1)
print("info matches ground truth:", info["branches"], "branches")

"""Checks `tree-remodel info --json` of a generated QSM against the generator's ground truth:
cylinders, added cylinders, branches per order, total length and cylinder volume."""
import json
import sys

info = json.load(open(sys.argv[1]))
truth = json.load(open(sys.argv[2]))
errors = []
if info["cylinders"] != len(truth["cylinders"]):
    errors.append(f"cylinders {info['cylinders']} != truth {len(truth['cylinders'])}")
if info["branches"] != len(truth["branches"]):
    errors.append(f"branches {info['branches']} != truth {len(truth['branches'])}")
for order in info["orders"]:
    expected = sum(1 for b in truth["branches"] if b["level"] == order["order"])
    if order["branches"] != expected:
        errors.append(f"order {order['order']}: {order['branches']} branches != {expected}")
if len(sys.argv) > 3 and sys.argv[3] == "added":
    added = sum(1 for c in truth["cylinders"] if c["added"])
    if info["addedCylinders"] != added or added == 0:
        errors.append(f"added cylinders {info['addedCylinders']} != truth {added}")
for key, name in (("totalLength", "totalLength"), ("cylinderVolume", "volume")):
    if abs(info[key] - truth[name]) > 1e-9 * abs(truth[name]):
        errors.append(f"{key} {info[key]} != truth {truth[name]}")
if not 0 < info["bones"] < info["cylinders"]:
    errors.append(f"bones {info['bones']}: simplification merged nothing")
if errors:
    print("\n".join(errors))
    sys.exit(1)
print("QSM info matches ground truth:", info["cylinders"], "cylinders,", info["branches"], "branches")

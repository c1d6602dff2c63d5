#!/usr/bin/env python3
"""Checks `tree-remodel info --json` of a file of several trees against the generator's truth:
as many trees as trunks, each with its trunk's base and its own branch count."""
import json
import sys


def main(info_path, truth_path):
    info = json.load(open(info_path))
    truth = json.load(open(truth_path))
    branches = truth["branches"]
    expected = {}
    for b in branches:
        tree = expected.setdefault(b["tree"], {"branches": 0, "base": None})
        tree["branches"] += 1
        if b["parent"] < 0:
            tree["base"] = b["attachPoint"]
    trees = info["trees"]
    if len(trees) != truth["trees"] or len(trees) != len(expected):
        sys.exit(f"{len(trees)} trees listed, the file holds {truth['trees']}")
    unmatched = dict(expected)
    for tree in trees:
        # The generated trees stand apart: the base says which one it is.
        match = None
        for key, want in unmatched.items():
            if max(abs(a - b) for a, b in zip(tree["base"], want["base"])) < 1e-3:
                match = key
        if match is None:
            sys.exit(f"tree {tree['id']} ({tree['trunk']}): no trunk of the truth at {tree['base']}")
        if tree["branches"] != unmatched[match]["branches"]:
            sys.exit(f"tree {tree['id']} ({tree['trunk']}): {tree['branches']} branches, "
                     f"the truth has {unmatched[match]['branches']}")
        if not tree["height"] > 0 or tree["bones"] < tree["branches"]:
            sys.exit(f"tree {tree['id']}: height {tree['height']}, {tree['bones']} bones")
        del unmatched[match]
    print(f"{len(trees)} trees match the truth")


if __name__ == "__main__":
    main(*sys.argv[1:3])

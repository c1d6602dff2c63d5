"""Compares test_forest_mpi.py's "Tree Tessellation" draws of a -np N run with the -np 1 run:
every run's ranks drew all the trees once between them, with the same camera, and the ranks'
GL primitive counts add up to the one-rank count exactly (each tree's level of detail depends
on its own distance only, not on which rank draws it).

    python3 compare_forest_draws.py ONE NP TREES
"""
import glob
import json
import sys

one_path, many_path, expected = sys.argv[1], sys.argv[2], int(sys.argv[3])


def draws(path):
    files = sorted(glob.glob(path + ".draws.rank*.json"))
    assert files, f"no draw files {path}.draws.rank*.json"
    return [json.load(open(f)) for f in files]


one, many = draws(one_path), draws(many_path)
for run, ranks in ((one_path, one), (many_path, many)):
    trees = sum(r["trees"] for r in ranks)
    assert trees == expected, f"{run}: {trees} trees drawn over the ranks, not {expected}"
    for r in ranks:
        assert max(abs(a - b) for a, b in zip(r["camera"], one[0]["camera"])) < 1e-9, (
            f"{run} rank {r['rank']}: camera {r['camera']}, one rank's {one[0]['camera']}")
total = sum(r["primitives"] for r in many)
assert total == one[0]["primitives"] > 0, (
    f"{len(many)} ranks drew {total} primitives, one rank {one[0]['primitives']}")
print(f"FOREST DRAWS MATCH: {expected} trees, {total} primitives over {len(many)} ranks "
      "as on one")

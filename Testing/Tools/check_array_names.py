#!/usr/bin/env python3
"""Keeps the array contract written once, in Filters/TreeArrayNames.h.

usage: check_array_names.py [--root DIR] [--self-test]

Fails (exit 1) on any of:
- code (Filters, Rendering, Examples, ParaView) that spells an array name of the header as a
  string literal where it looks an array up or names one (GetArray("Width"),
  SetName("Width"), ...): it must use treeremodel::arrays::Width;
- a test (C++ under Testing/ and Core/Testing, Python under Testing/Python) that looks up an
  array by a name the header does not hold, unless the name is one of VTK's or a test's own
  (see OTHER_NAMES): a typo there would test nothing;
- a constant of the header that docs/ does not describe.
Tests keep literal names on purpose: they pin the names that saved files carry, so a renamed
constant fails them instead of passing silently.
"""
import argparse
import os
import re
import sys

HEADER = os.path.join("Filters", "TreeArrayNames.h")
CODE_DIRS = ("Filters", "Rendering", "Examples", "ParaView")
TEST_DIRS = ("Testing", os.path.join("Core", "Testing"))
DOC_DIR = "docs"

# Calls whose first string argument is an array name.
CXX_LOOKUP = re.compile(
    r"\b(?:GetArray|GetAbstractArray|HasArray|RemoveArray|GetArrayByName|SetName|"
    r"SetActiveScalars|SetActiveVectors|GetArrayIndex)\s*\(\s*\"([A-Za-z][A-Za-z0-9_]*)\"")
PY_LOOKUP = re.compile(
    r"(?:GetArray|GetAbstractArray|HasArray|RemoveArray|SetName)\s*\(\s*['\"]([A-Za-z][A-Za-z0-9_]*)['\"]"
    r"|(?:PointData|CellData|FieldData)\s*\[\s*['\"]([A-Za-z][A-Za-z0-9_]*)['\"]")
CONSTANT = re.compile(r"constexpr\s+const\s+char\s*\*\s*(\w+)\s*=\s*\"([^\"]+)\"\s*;")

# VTK's own array names, which a test may look up beside the chain's (no test does today but
# the self-test; add a test's own scratch names here when one needs them).
OTHER_NAMES = {"Normals", "TCoords", "vtkOriginalCellIds", "vtkOriginalPointIds"}


def header_names(root):
    with open(os.path.join(root, HEADER), encoding="utf-8") as f:
        return dict((value, name) for name, value in CONSTANT.findall(f.read()))


def files_under(root, dirs, suffixes):
    for d in dirs:
        for folder, subdirs, files in os.walk(os.path.join(root, d)):
            subdirs[:] = [s for s in subdirs if not s.startswith(".") and s != "__pycache__"]
            for name in sorted(files):
                if name.endswith(suffixes):
                    yield os.path.join(folder, name)


def lookups(path):
    """(line, name) of each array name looked up by a string literal in `path`."""
    with open(path, encoding="utf-8", errors="replace") as f:
        text = f.read()
    pattern = PY_LOOKUP if path.endswith(".py") else CXX_LOOKUP
    for m in pattern.finditer(text):
        name = next(g for g in m.groups() if g)
        yield text.count("\n", 0, m.start()) + 1, name


def check(root, names):
    problems = []
    for path in files_under(root, CODE_DIRS, (".h", ".cxx")):
        if os.sep + "Testing" + os.sep in path:
            continue
        for line, name in lookups(path):
            if name in names:
                problems.append("%s:%d: \"%s\" spelled out: use treeremodel::arrays::%s"
                                % (os.path.relpath(path, root), line, name, names[name]))
    for path in files_under(root, TEST_DIRS, (".h", ".cxx", ".py")):
        if os.sep + "Tools" + os.sep in path:
            continue  # this checker and its kind
        for line, name in lookups(path):
            if name not in names and name not in OTHER_NAMES:
                problems.append("%s:%d: the test looks up \"%s\", which TreeArrayNames.h does "
                                "not hold" % (os.path.relpath(path, root), line, name))
    docs = ""
    for path in files_under(root, (DOC_DIR,), (".md",)):
        with open(path, encoding="utf-8") as f:
            docs += f.read()
    for value, name in sorted(names.items()):
        if "`" + value + "`" not in docs:
            problems.append("%s: %s (\"%s\") is described nowhere in docs/" % (HEADER, name, value))
    return problems


def self_test():
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        def write(rel, text):
            path = os.path.join(root, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        write(HEADER, 'constexpr const char* Width = "Width";\n'
                      'constexpr const char* BonePose = "BonePose";\n')
        write("docs/design.md", "`Width` and `BonePose`\n")
        write("Filters/vtkGood.cxx", 'a->GetArray(arrays::Width); b->GetArray("Normals");\n')
        write("Testing/Cxx/TestGood.cxx", 'p->GetArray("Width"); p->GetArray("Normals");\n')
        write("Testing/Python/good.py", "m.PointData['BonePose']\n")
        names = header_names(root)
        assert check(root, names) == [], check(root, names)
        write("Rendering/vtkBad.cxx", 'x->GetFieldData()->GetArray("BonePose");\n')
        write("Testing/Cxx/TestBad.cxx", 'y->GetArray("Widht");\n')
        write("Testing/Python/bad.py", "z.GetArray('BonPose')\n")
        write("docs/design.md", "`Width` only\n")
        problems = check(root, names)
        expected = ["vtkBad.cxx:1", "TestBad.cxx:1", "bad.py:1", "BonePose (\"BonePose\")"]
        for part in expected:
            assert any(part in p for p in problems), (part, problems)
        assert len(problems) == 4, problems
    print("self-test OK: literals in code, unknown names in tests and undocumented constants "
          "are found, clean sources pass")
    return 0


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", default=".")
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    names = header_names(args.root)
    if not names:
        print("no constants found in " + HEADER)
        return 1
    problems = check(args.root, names)
    for p in problems:
        print(p)
    if problems:
        return 1
    print("array names OK: %d names in %s, none spelled out in the code, every test's name "
          "known, all described in docs/" % (len(names), HEADER))
    return 0


if __name__ == "__main__":
    sys.exit(main())

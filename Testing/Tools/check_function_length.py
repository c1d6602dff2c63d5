#!/usr/bin/env python3
"""Fails when a C++ function in the project's libraries is longer than a limit.

usage: check_function_length.py [--limit N] [--root DIR] [--allow FILE:FUNCTION ...]
                                [--allow-file LIST] [--list] [--self-test] [DIR ...]

Scans the .h/.cxx (and .hxx/.txx/.cpp) files under each DIR (relative to --root, default
the working directory; default DIRs: Core Filters Rendering), skipping every folder named
Testing or Examples. A function's length is the lines from its body's opening brace to its
closing one, both counted. Prints FILE:LINE: FUNCTION is N lines (limit L) for each one
over the limit (default 120) and exits 1 if there is any.

--allow FILE:FUNCTION (FILE relative to --root, FUNCTION as printed or its last name part)
lets one long function pass; --allow-file reads such entries, one a line, `#` comments.
An entry that no longer matches a long function is reported as stale, not an error, so
that splitting a function never breaks the test. --list prints every function found and
its length; --self-test checks the parser on tricky sources and exits.

The parser knows comments, string and character literals (raw strings with any delimiter
and prefix, digit separators), preprocessor lines, lambdas (counted in the function they
are in; at namespace scope, as a function of their own), class-inline methods (named
Class::Method), constructors' member initializers with braces, and aggregate initializers.
Braces that do not balance in a file are an error, so a file it cannot read is not passed
silently.
"""
import argparse
import os
import re
import sys

SOURCE_SUFFIXES = (".h", ".hxx", ".txx", ".cxx", ".cpp")
SKIPPED_DIRS = {"Testing", "Examples"}
KEYWORDS = {"if", "for", "while", "switch", "catch", "return", "sizeof", "alignof", "decltype",
            "noexcept", "static_assert", "typeid", "new", "delete", "throw", "do", "else",
            "__attribute__", "alignas", "requires"}
QUALIFIERS = re.compile(
    r"^(\s*(const|volatile|override|final|mutable|constexpr|&&|&|"
    r"noexcept\s*(\([^()]*(\([^()]*\))*[^()]*\))?|throw\s*\(\s*\)))*\s*(->.*)?$", re.S)


def quoted_end(src, i):
    """Index just past the string or character literal whose opening quote is at `i` (or past
    the end of its line, where it is not closed there)."""
    quote, j, n = src[i], i + 1, len(src)
    while j < n and src[j] != quote and src[j] != "\n":
        j += 2 if src[j] == "\\" else 1
    return j + 1


def strip_source(src):
    """The source with comments, literals and preprocessor lines blanked; newlines kept, so
    that offsets still give the right line numbers."""
    out = []
    i, n = 0, len(src)
    line_start = True  # only blanks since the last newline
    while i < n:
        c = src[i]
        if c == "\n":
            out.append(c)
            i += 1
            line_start = True
            continue
        if line_start and c == "#":
            # a directive, with its continuation lines
            j = i
            while True:
                e = src.find("\n", j)
                if e < 0:
                    e = n
                    break
                if src[e - 1] != "\\":
                    break
                j = e + 1
            out.append("\n" * src.count("\n", i, e))
            i = e
            continue
        if not c.isspace():
            line_start = False
        if src.startswith("//", i):
            e = src.find("\n", i)
            i = n if e < 0 else e
            continue
        if src.startswith("/*", i):
            e = src.find("*/", i + 2)
            e = n if e < 0 else e + 2
            out.append(" " + "\n" * src.count("\n", i, e))
            i = e
            continue
        if c == '"':
            m = re.search(r"(?:u8|u|U|L)?R$", src[max(0, i - 3):i])
            prefix_start = i - len(m.group(0)) if m else i
            raw = m is not None and (prefix_start == 0 or not
                                     (src[prefix_start - 1].isalnum() or src[prefix_start - 1] == "_"))
            if raw:
                d = re.match(r'"([^()\\\s]{0,16})\(', src[i:])
                if d:
                    end = ")" + d.group(1) + '"'
                    e = src.find(end, i + len(d.group(0)))
                    e = n if e < 0 else e + len(end)
                    out.append('""' + "\n" * src.count("\n", i, e))
                    i = e
                    continue
            out.append('""')
            i = quoted_end(src, i)
            continue
        if c == "'":
            # a digit separator (1'000'000) is part of its number
            k = i - 1
            while k >= 0 and (src[k].isalnum() or src[k] in "_.'"):
                k -= 1
            if k + 1 < i and src[k + 1].isdigit():
                out.append(c)
                i += 1
                continue
            out.append("''")
            i = quoted_end(src, i)
            continue
        out.append(c)
        i += 1
    return "".join(out)


def top_level_groups(head):
    """(start, end) of each parenthesised group at depth 0 of `head`."""
    groups, depth, start = [], 0, 0
    for k, c in enumerate(head):
        if c == "(":
            if depth == 0:
                start = k
            depth += 1
        elif c == ")" and depth > 0:
            depth -= 1
            if depth == 0:
                groups.append((start, k + 1))
    return groups


def split_initializers(rest):
    """For the text after a parameter list: (qualifiers, initializer list or None)."""
    depth = 0
    for k, c in enumerate(rest):
        if c in "([<{":
            depth += 1
        elif c in ")]>}" and depth > 0:
            depth -= 1
        elif c == ":" and depth == 0:
            if rest[k:k + 2] == "::" or (k > 0 and rest[k - 1] == ":"):
                continue
            return rest[:k], rest[k + 1:]
    return rest, None


NAME_BEFORE = re.compile(
    r"((?:[A-Za-z_]\w*(?:\s*<[^;{}()]*>)?\s*::\s*)*"
    r"(?:~\s*[A-Za-z_]\w*|operator\s*(?:\(\s*\)|\[\s*\]|""\s*\w+|new\s*(?:\[\s*\])?|"
    r"delete\s*(?:\[\s*\])?|[^\w\s(]+|[A-Za-z_][\w\s:<>*&]*?)|[A-Za-z_]\w*))\s*$")


def classify_head(head):
    """What a `{` opens, from the text before it back to the last `;`, `{` or `}`:
    ('f', name) a function body, ('l', None) a lambda's, ('i', None) a member initializer's
    braces (the head goes on), ('c', name) a class, ('b', None) any other block."""
    h = " ".join(head.split())
    if not h:
        return "b", None
    # access specifiers and labels before a declaration
    h = re.sub(r"^(?:(?:public|protected|private)\s*:(?!:)\s*)+", "", h)
    m = re.match(r"^(?:template\s*<.*>\s*)?(?:typedef\s+)?(class|struct|union)\b\s*(?:\w+\s+)*?([A-Za-z_]\w*)?"
                 r"\s*(?:final\s*)?(?:<[^{}]*>\s*)?(?::[^(){}]*)?$", h)
    if m and "(" not in h.split(":")[0]:
        return "c", m.group(2) or "(anonymous)"
    if re.match(r"^(?:enum|namespace|extern)\b", h) or h.endswith("="):
        return "b", None
    for start, end in top_level_groups(h):
        before = h[:start]
        if before.rstrip().endswith("]") and not re.search(r"\boperator\s*\[\s*\]$", before.rstrip()):
            return "l", None  # [captures](parameters) ... {
        quals, inits = split_initializers(h[end:])
        if not QUALIFIERS.match(quals):
            continue
        name = NAME_BEFORE.search(before)
        if not name:
            continue
        text = re.sub(r"\s+", "", name.group(1)) if "operator" not in name.group(1) else \
            re.sub(r"\s*::\s*", "::", name.group(1).strip())
        last = text.split("::")[-1]
        if last in KEYWORDS:
            return "b", None
        # `int x = f(1) {` is no function; a default argument's `=` is inside the group
        outside = re.sub(r"<[^<>]*>", "", before)
        if "=" in re.sub(r"operator\s*\S+", "", outside):
            return "b", None
        if inits is not None and re.search(r"[\w>]\s*$", inits):
            return "i", None  # Foo() : member{ ... }
        return "f", text
    if re.search(r"\]\s*(?:mutable\s*)?(?:->[^{}]*)?$", h) and "[" in h:
        return "l", None  # [captures] { (no parameter list)
    return "b", None


def functions(path, text=None):
    """[(line, name, length)] of the functions defined in one file; raises ValueError when
    its braces do not balance."""
    if text is None:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
    s = strip_source(text)
    found = []
    stack = []  # (kind, brace line, name line, name)
    line = 1
    head_start, head_line = 0, 1
    lambda_var = re.compile(r"([A-Za-z_]\w*)\s*(?:\[[^\]]*\])?\s*=\s*\[")
    for k, c in enumerate(s):
        if c == "\n":
            line += 1
        elif c == "{":
            in_function = any(kind in "fl" for kind, _, _, _ in stack)
            in_aggregate = any(kind == "b" for kind, _, _, _ in stack) and not in_function and \
                stack[-1][0] == "b" and stack[-1][3] == "="
            head = s[head_start:k]
            if in_function or in_aggregate:
                kind, name = "b", None
            else:
                kind, name = classify_head(head)
                if kind == "l":
                    var = lambda_var.search(head)
                    kind, name = "f", (var.group(1) if var else "") + " (lambda)"
                elif kind == "b" and re.search(r"=\s*$", head):
                    name = "="  # an initializer: no functions inside it but lambdas'
            if kind == "f":
                classes = [n for kd, _, _, n in stack if kd == "c"]
                if classes and "::" not in name.split("operator")[0]:
                    name = "::".join(classes + [name])
                # the line of the parameter list (the name's, in VTK's style)
                paren = head.find("(")
                at = paren if paren >= 0 else len(head) - len(head.lstrip())
                name_line = head_line + head.count("\n", 0, at)
                stack.append(("f", line, name_line, name))
            else:
                stack.append((kind, line, line, name))
            if kind != "i":
                head_start, head_line = k + 1, line
        elif c == "}":
            if not stack:
                raise ValueError(f"{path}:{line}: a '}}' that closes nothing")
            kind, brace_line, name_line, name = stack.pop()
            if kind == "f":
                found.append((name_line, name, line - brace_line + 1))
            if kind != "i":
                head_start, head_line = k + 1, line
        elif c == ";":
            if not (stack and stack[-1][0] == "i"):
                head_start, head_line = k + 1, line
    if stack:
        kind, brace_line, _, name = stack[-1]
        raise ValueError(f"{path}:{brace_line}: a '{{' never closed ({name or kind})")
    return found


def source_files(root, dirs):
    for d in dirs:
        top = os.path.join(root, d)
        if os.path.isfile(top):
            yield top
            continue
        if not os.path.isdir(top):
            sys.exit(f"check_function_length: no such directory {top}")
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = sorted(x for x in dirnames if x not in SKIPPED_DIRS)
            for f in sorted(filenames):
                if f.endswith(SOURCE_SUFFIXES):
                    yield os.path.join(dirpath, f)


def read_allow_file(path):
    entries = []
    with open(path) as f:
        for number, raw in enumerate(f, 1):
            entry = raw.split("#", 1)[0].strip()
            if not entry:
                continue
            if ":" not in entry:
                sys.exit(f"{path}:{number}: '{entry}' is not FILE:FUNCTION")
            entries.append(entry)
    return entries


def allowed(entry, rel, name):
    file, _, function = entry.partition(":")
    return os.path.normpath(file) == os.path.normpath(rel) and \
        function in (name, name.split("::")[-1])


SELF_TEST = r'''
#include "x.h"
#define OPEN {
#define LONG_MACRO(x) \
  void x() {
const char* s = "}{ \" {";
const char* r = R"glsl(
} { void Fake() {
)glsl";
const char* r2 = u8R"(})";
char c = '{', d = '\'';
long big = 1'000'000;
/* } { */ // } {
namespace outer { namespace {
struct Table { int a; int b; } table[] = { { 1, 2 }, { 3, 4 } };
int Free(int a = 3)
{
  auto l = [&](int b) { if (b) { return a; } return b; };
  std::sort(x, y, [](int p, int q) { return p < q; });
  return l(a);
}
auto lambda = [](int v) -> int
{
  return v;
};
} }
class Outer : public Base<int>
{
public:
  Outer() : A{ 1 }, B(2), C{} { this->Run(); }
  int Get() const override { return this->A; }
  bool operator()(int x) const noexcept { return x > 0; }
  int& operator[](int i) { return this->A; }
  struct Inner
  {
    void Step() &&
    {
    }
  };
private:
  int A{ 0 }, B = 1, C;
};
template <typename T, int N = 2>
T Outer::Templated(T t) const -> T
{
  for (int i = 0; i < N; ++i)
  {
    t += T{};
  }
  return t;
}
Outer::~Outer() = default;
Outer::~Outer2()
{
}
'''
SELF_EXPECT = [
    ("Free", 16, 5), ("lambda (lambda)", 22, 3), ("Outer::Outer", 30, 1), ("Outer::Get", 31, 1),
    ("Outer::operator()", 32, 1), ("Outer::operator[]", 33, 1), ("Outer::Inner::Step", 36, 2),
    ("Outer::Templated", 44, 7), ("Outer::~Outer2", 53, 2),
]


def self_test():
    found = {(name, line): length for line, name, length in functions("self-test", SELF_TEST)}
    failures = []
    expected = SELF_EXPECT
    for name, line, length in expected:
        if found.get((name, line)) != length:
            failures.append(f"{name} at line {line}: expected {length} lines, got "
                            f"{found.get((name, line))}")
    names = {name for name, _ in found}
    for fake in ("Fake", "x", "sort", "l (lambda)", "Table", "if"):
        if any(n == fake or n.endswith("::" + fake) for n in names):
            failures.append(f"found a function {fake} that is none")
    if len(found) != len(expected):
        failures.append(f"found {sorted(found)}, expected {len(expected)} functions")
    for bad in ("void f()\n{\n", "}\n", "void g() { R\"x(})x\" }}"):
        try:
            functions("bad", bad)
            failures.append(f"unbalanced source {bad!r} passed")
        except ValueError:
            pass
    failures += command_line_test()
    if failures:
        sys.exit("self-test failed:\n  " + "\n  ".join(failures))
    print(f"self-test OK: {len(expected)} functions, unbalanced sources refused, a long "
          f"function fails the check unless allowed, Testing folders skipped")


def command_line_test():
    """The script itself on a tree with a 121-line function: it fails naming it, passes with
    it allowed, and skips the same function in a Testing folder."""
    import subprocess
    import tempfile
    failures = []
    body = "".join(f"  x += {i};\n" for i in range(119))
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "Core", "Testing"))
        for where in ("Core/long.cxx", "Core/Testing/long.cxx"):
            with open(os.path.join(root, where), "w") as f:
                f.write(f"// a comment\nint Long(int x)\n{{\n{body}}}\nint Short() {{ return 1; }}\n")

        def run(*extra):
            done = subprocess.run([sys.executable, __file__, "--root", root, *extra, "Core"],
                                  capture_output=True, text=True)
            return done.returncode, done.stdout + done.stderr
        code, out = run()
        if code != 1 or "Core/long.cxx:2: Long is 121 lines (limit 120)" not in out or \
                "Testing" in out:
            failures.append(f"a 121-line function: exit {code}, output {out!r}")
        code, out = run("--allow", "Core/long.cxx:Long")
        if code != 0 or "allowed" not in out:
            failures.append(f"the long function allowed: exit {code}, output {out!r}")
        code, out = run("--limit", "121")
        if code != 0:
            failures.append(f"--limit 121: exit {code}, output {out!r}")
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dirs", nargs="*", default=["Core", "Filters", "Rendering"])
    parser.add_argument("--root", default=".")
    parser.add_argument("--limit", type=int, default=120)
    parser.add_argument("--allow", action="append", default=[])
    parser.add_argument("--allow-file")
    parser.add_argument("--list", action="store_true")
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args()
    if args.self_test:
        self_test()
        return
    allow = list(args.allow) + (read_allow_file(args.allow_file) if args.allow_file else [])
    used = set()
    long_ones, errors, count = [], [], 0
    for path in source_files(args.root, args.dirs):
        rel = os.path.relpath(path, args.root)
        try:
            found = functions(path)
        except ValueError as error:
            errors.append(str(error).replace(path, rel, 1))
            continue
        for line, name, length in found:
            count += 1
            if args.list:
                print(f"{rel}:{line}: {name} {length}")
            if length <= args.limit:
                continue
            entry = next((e for e in allow if allowed(e, rel, name)), None)
            if entry:
                used.add(entry)
                print(f"{rel}:{line}: {name} is {length} lines (allowed: {entry})")
            else:
                long_ones.append(f"{rel}:{line}: {name} is {length} lines (limit {args.limit})")
    for entry in allow:
        if entry not in used:
            print(f"note: allow-list entry {entry} matches no long function: drop it")
    for message in errors:
        print(f"error: cannot parse {message}")
    for message in long_ones:
        print(message)
    if errors or long_ones:
        sys.exit(f"{len(long_ones)} function(s) over {args.limit} lines, {len(errors)} "
                 f"file(s) not parsed; split them along their steps (see docs/design.md)")
    print(f"function length OK: {count} functions, none over {args.limit} lines "
          f"({len(used)} allowed)")


if __name__ == "__main__":
    main()

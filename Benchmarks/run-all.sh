#!/usr/bin/env bash
# Runs every benchmark of docs/benchmarks.md on a built tree (build/), each
# beside its baseline. Trees are generated once into DIR (default
# /tmp/treeremodel-bench, ~200 MB). Run on an otherwise idle machine.
set -euo pipefail
cd "$(dirname "$0")/.."
bench=build/bin/treeremodel-bench
dir="${1:-/tmp/treeremodel-bench}"
mkdir -p "$dir"
echo "## reader (issue 2)"
"$bench" reader --branches 50000 --dir "$dir"
"$bench" pages
echo "## skeleton (issue 3)"
"$bench" skeleton --dir "$dir"
echo "## wrap + weigh (issue 4)"
"$bench" wrap --dir "$dir" 2>/dev/null
echo "## Table 1 (issue 5)"
bash scripts/run-headless.sh "$bench" table1 --plot docs/benchmark-table1.png
echo "## animation cost (issue 6)"
bash scripts/run-headless.sh "$bench" animation --frames 40 --rounds 3
echo "## QSM cylinder tables (issue 13)"
qsm=()
[ -f ../shared/data/qsm-simpleforest.csv ] && qsm=(--qsm ../shared/data/qsm-simpleforest.csv)
"$bench" qsm --dir "$dir" "${qsm[@]}" 2>/dev/null
echo "## close-up surface quality (issue 20)"
"$bench" surface --dir "$dir"

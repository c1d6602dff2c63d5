#!/bin/bash
# Resident memory of a command over its run (issue 19: which stage holds the peak):
#   Benchmarks/rss-sample.sh OUT.txt COMMAND...   writes "seconds KB" every 20 ms to OUT.txt
# then e.g.  awk '$2 > m { m = $2; t = $1 } END { print m " KB at " t " s" }' OUT.txt
set -u
out=$1
shift
"$@" >/dev/null 2>&1 &
pid=$!
t0=$(date +%s%N)
: >"$out"
while kill -0 "$pid" 2>/dev/null; do
  kb=$(awk '/^VmRSS/ { print $2 }' "/proc/$pid/status" 2>/dev/null)
  now=$(date +%s%N)
  [ -n "$kb" ] && printf '%d.%03d %s\n' $(((now - t0) / 1000000000)) $((((now - t0) / 1000000) % 1000)) "$kb" >>"$out"
  sleep 0.02
done
wait "$pid"

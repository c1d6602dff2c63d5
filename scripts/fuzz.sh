#!/usr/bin/env bash
# Builds the libFuzzer targets (Testing/Fuzz, clang, ASan+UBSan) and runs each for a
# bounded time on the committed corpus (Testing/Fuzz/corpus/{chain,reader,qsm,vtp,mat,vtp-xml}:
# what the fuzzers found beyond the seeds) plus freshly generated seeds (make_fuzz_seeds,
# make_vtp_seeds). Fails on any crash, hang (-timeout), memory blow-up (-rss_limit_mb), leak or
# UB report.
#   fuzz.sh [SECONDS_PER_FUZZER]        default 75
#   FUZZ_MERGE=1 fuzz.sh ...            afterwards merge what was found into the corpus
# fuzz_vtp_xml (.vtp bytes through CheckVtpStructure, then VTK's XML reader and our consumers)
# runs with a fixed seed and run count, and without leak reports: VTK 9.1's reader leaks some
# of the arrays of a damaged file (its own objects, no frame of ours). Its run is the same on
# every machine (a slower one runs a prefix of it), and it was clean here.
#   FUZZ_VTP_XML=1 fuzz.sh ...          fuzz_vtp_xml to explore instead: any seed, leaks reported,
#                                       -fork=1 -ignore_crashes=1 (each crash's stack says whether
#                                       it is VTK's reader or ours; see its log)
#   FUZZ_BUILD=DIR fuzz.sh ...          build in DIR instead of build-fuzz
# Artifacts (the failing inputs) land in build-fuzz/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-75}"
build="${FUZZ_BUILD:-build-fuzz}"
cmake -S Testing/Fuzz -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j"$(nproc)"

work="$build/run"
rm -rf "$work" && mkdir -p "$work/seeds" "$work/vtp-seeds" "$build/artifacts"
"$build/make_fuzz_seeds" "$work/seeds" >/dev/null
"$build/make_vtp_seeds" "$work/vtp-seeds" >/dev/null
mkdir -p "$work/vtp-xml-seeds" && mv "$work/vtp-seeds"/vtp-xml-*.vtp "$work/vtp-xml-seeds/"
flags=(-timeout=10 -rss_limit_mb=2048 -max_total_time="$seconds" -print_final_stats=1
  -error_exitcode=77 -timeout_exitcode=78)
obj=(-dict=Testing/Fuzz/obj.dict -max_len=65536)

# The fuzzers at once (on two cores); new inputs go to a scratch dir, not the repo.
# fuzz_vtp's inputs are short corruption programs on generated trees (FuzzTreeVtp.h).
# fuzz_mat: TreeQSM .mat files through the structure check and libmatio (corpus/mat). Its
# malloc limit is above the RSS limit: libmatio reserves what a header claims without touching
# it; the structure check refuses each such header found so far (sparse arrays among them),
# and the RSS limit still fails any memory that is used.
fuzzers=(reader chain qsm vtp mat)
fuzzers+=(vtp_xml)
pids=()
for f in "${fuzzers[@]}"; do
  mkdir -p "$work/$f"
  case "$f" in
    qsm) args=("${obj[@]}" Testing/Fuzz/corpus/qsm "$work/seeds") ;;
    vtp) args=(-max_len=512 -len_control=20 Testing/Fuzz/corpus/vtp "$work/vtp-seeds") ;;
    mat) args=(-max_len=20000 -malloc_limit_mb=16000 Testing/Fuzz/corpus/mat) ;; # new inputs: $work/mat
    vtp_xml)
      if [ "${FUZZ_VTP_XML:-0}" = 1 ]; then
        args=(-max_len=65536 -fork=1 -ignore_crashes=1)
      else
        args=(-max_len=65536 -seed=1 -runs=30000 -detect_leaks=0)
      fi
      args+=(Testing/Fuzz/corpus/vtp-xml "$work/vtp-xml-seeds") ;;
    *) args=("${obj[@]}" Testing/Fuzz/corpus/chain Testing/Fuzz/corpus/reader "$work/seeds") ;;
  esac
  leaks=1
  [ "$f" = vtp_xml ] && [ "${FUZZ_VTP_XML:-0}" != 1 ] && leaks=0
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=$leaks" \
    "$build/fuzz_$f" "${flags[@]}" -artifact_prefix="$build/artifacts/$f-" "$work/$f" "${args[@]}" \
    >"$work/$f.log" 2>&1 &
  pids+=($!)
done
status=0
i=0
for f in "${fuzzers[@]}"; do
  if wait "${pids[$i]}"; then
    echo "== fuzz_$f: clean for ${seconds}s ($(grep -ao 'stat::number_of_executed_units: [0-9]*' "$work/$f.log" | grep -o '[0-9]*$') runs," \
      "$(grep -ao 'stat::average_exec_per_sec: *[0-9]*' "$work/$f.log" | grep -o '[0-9]*$') exec/s)"
  else
    status=1
    echo "== fuzz_$f FAILED; input in $build/artifacts/, log:"
    tail -n 60 "$work/$f.log"
  fi
  i=$((i + 1))
done
if [ "${FUZZ_VTP_XML:-0}" = 1 ]; then
  # -ignore_crashes: each crash is an input to triage (VTK's reader, or ours: the stack says)
  echo "== fuzz_vtp_xml: $(ls "$build/artifacts" | grep -c '^vtp_xml-crash' || true) crashing inputs in $build/artifacts/"
fi
if [ "${FUZZ_MERGE:-0}" = 1 ]; then
  # Keep the committed corpus small: only inputs (cut to 3000 bytes) that add edges;
  # corpus/reader holds only what corpus/chain does not already cover.
  "$build/fuzz_chain" -merge=1 -use_counters=0 -max_len=3000 -timeout=10 \
    Testing/Fuzz/corpus/chain "$work/chain" 2>&1 | grep -a "MERGE-OUTER: [0-9]* new" || true
  rm -rf "$work/both" && mkdir -p "$work/both"
  cp Testing/Fuzz/corpus/chain/* Testing/Fuzz/corpus/reader/* "$work/both/"
  "$build/fuzz_reader" -merge=1 -use_counters=0 -max_len=3000 -timeout=10 \
    "$work/both" "$work/reader" 2>&1 | grep -a "MERGE-OUTER: [0-9]* new" || true
  for x in "$work/both"/*; do
    [ -e "Testing/Fuzz/corpus/chain/${x##*/}" ] || cp "$x" Testing/Fuzz/corpus/reader/
  done
  "$build/fuzz_qsm" -merge=1 -use_counters=0 -max_len=3000 -timeout=10 \
    Testing/Fuzz/corpus/qsm "$work/qsm" 2>&1 | grep -a "MERGE-OUTER: [0-9]* new" || true
  "$build/fuzz_vtp" -merge=1 -use_counters=0 -max_len=512 -timeout=10 \
    Testing/Fuzz/corpus/vtp "$work/vtp" 2>&1 | grep -a "MERGE-OUTER: [0-9]* new" || true
fi
exit "$status"

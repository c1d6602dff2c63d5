#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine and runs the whole test suite through ctest:
#   1. the VTK 9.1 modules, the CLI and every unit test;
#   2. the fuzzers (Testing/Fuzz, clang + libFuzzer + ASan/UBSan), a bounded run each on
#      the committed corpus;
#   3. the same suite again built with ASan + UBSan (build-asan/), rendering tests included;
#   4. the ParaView 5.11 plugin and its pvbatch tests (last: it swaps the SDK).
# Each SDK is installed when its turn comes (they cannot coexist on Debian 12).
#   FUZZ_SECONDS=N  seconds per fuzzer in stage 2 (default 75)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"
stage_start=$SECONDS
stage_done() { echo "=== $1 took $((SECONDS - stage_start)) s"; stage_start=$SECONDS; }

echo "=== [1/4] VTK 9.1 module suite"
bash scripts/install-deps.sh vtk
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON >/dev/null
cmake --build build -j"$jobs"
(cd build && bash ../scripts/run-headless.sh ctest --output-on-failure -j"$jobs" --timeout 600)
stage_done "[1/4]"

echo "=== [2/4] fuzzers (${FUZZ_SECONDS:-75} s each)"
bash scripts/fuzz.sh "${FUZZ_SECONDS:-75}"
stage_done "[2/4]"

echo "=== [3/4] VTK 9.1 module suite under AddressSanitizer + UndefinedBehaviorSanitizer"
san="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUILD_TESTING=ON \
  -DTREEREMODEL_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS="$san" -DCMAKE_C_FLAGS="$san" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
# Set before the build too: gtest_discover_tests runs the test programs at build time.
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:verify_asan_link_order=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/Testing/Sanitizers/lsan.supp:print_suppressions=0"
cmake --build build-asan -j"$jobs"
# Mesa's GL driver (swrast_dri.so: llvmpipe) is dlopen'ed by libGLX_mesa and dlclose'd
# before exit; its globals go with it, so LeakSanitizer then reports the blocks they held
# (2 x 56 bytes per process that renders, frames unsymbolizable and misattributed to
# whichever library now occupies the addresses). Preloading the driver keeps it mapped
# until the leak check (verify_asan_link_order=0 allows a preload ahead of libasan).
# The rendering tests then run clean, so none is excluded. The preload applies to ctest
# and the tests only (not to Xvfb).
dri="$(ls /usr/lib/*/dri/swrast_dri.so 2>/dev/null | head -n 1 || true)"
(cd build-asan && bash ../scripts/run-headless.sh env ${dri:+LD_PRELOAD="$dri"} \
  ctest --output-on-failure -j"$jobs" --timeout 1200)
unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
stage_done "[3/4]"

echo "=== [4/4] ParaView 5.11 plugin"
bash scripts/install-deps.sh paraview
cmake -S . -B build-paraview -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON \
  -DTREEREMODEL_PARAVIEW_PLUGIN=ON >/dev/null
cmake --build build-paraview -j"$jobs"
(cd build-paraview && bash ../scripts/run-headless.sh ctest --output-on-failure --timeout 600)
stage_done "[4/4]"

#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine and runs the whole test suite through ctest:
#   1. the VTK 9.1 modules, the CLI and every unit test;
#   2. the ParaView 5.11 plugin and its pvbatch tests.
# Each SDK is installed when its turn comes (they cannot coexist on Debian 12).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"

echo "=== [1/2] VTK 9.1 module suite"
bash scripts/install-deps.sh vtk
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON >/dev/null
cmake --build build -j"$jobs"
(cd build && bash ../scripts/run-headless.sh ctest --output-on-failure -j"$jobs" --timeout 600)

echo "=== [2/2] ParaView 5.11 plugin"
bash scripts/install-deps.sh paraview
cmake -S . -B build-paraview -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON \
  -DTREEREMODEL_PARAVIEW_PLUGIN=ON >/dev/null
cmake --build build-paraview -j"$jobs"
(cd build-paraview && bash ../scripts/run-headless.sh ctest --output-on-failure --timeout 600)

#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds TreeRemodel and runs the main job on
# the bundled sample tree: read it, print its structure, remodel it (skeleton and
# skinned mesh), render it with the tessellation mapper, and animate it in the wind; then
# the same for a laser-scanned tree, as a QSM cylinder table the generator writes.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh vtk
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target tree-remodel
sample=Testing/Data/sample-tree.obj
mkdir -p out
./build/bin/tree-remodel info "$sample"
./build/bin/tree-remodel remodel "$sample" --skeleton out/sample-skeleton.vtp --mesh out/sample-mesh.vtp
bash scripts/run-headless.sh ./build/bin/tree-remodel render "$sample" --size 480x600 --frames 5 \
  --image out/sample-tree.png --json
bash scripts/run-headless.sh ./build/bin/tree-remodel animate "$sample" --frames 48 --wind 2 \
  --size 320x400 --out out/sample-wind
# A laser-scanned tree: a TreeQSM table with real scans' oddities, remodelled and drawn.
./build/bin/tree-remodel generate out/scan-qsm.txt --qsm treeqsm --branches 400 --levels 4 \
  --oddities --z-up
./build/bin/tree-remodel info out/scan-qsm.txt
./build/bin/tree-remodel remodel out/scan-qsm.txt --mesh out/scan-mesh.vtp
bash scripts/run-headless.sh ./build/bin/tree-remodel render out/scan-qsm.txt --size 480x600 \
  --frames 5 --image out/scan-tree.png --json
echo "Open out/sample-skeleton.vtp and out/sample-mesh.vtp in ParaView (colour by Level);"
echo "out/sample-tree.png is the tree drawn by the tessellation mapper;"
echo "out/sample-wind/frame_0000.png ... frame_0047.png are two seconds of it in the wind;"
echo "out/scan-qsm.txt is a generated QSM, out/scan-mesh.vtp its mesh, out/scan-tree.png its picture."

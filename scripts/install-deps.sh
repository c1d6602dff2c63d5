#!/usr/bin/env bash
# Installs what TreeRemodel needs from Debian 12's packages.
#   install-deps.sh vtk       the VTK 9.1 SDK and the test tools (default)
#   install-deps.sh paraview  the ParaView 5.11 plugin SDK
# Debian cannot hold both SDKs at once (python3-vtk9 conflicts with
# python3-paraview), so each call swaps in the one asked for.
set -euo pipefail
sdk="${1:-vtk}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive

common=(build-essential cmake pkg-config python3 libopenmesh-dev libglm-dev libgtest-dev
  libbenchmark-dev libfast-float-dev nlohmann-json3-dev xvfb xauth libgl1-mesa-dri
  libosmesa6-dev
  libtinygltf-dev # vtkTreeGLTFWriter (in the VTK and the ParaView builds) and its round trip
  libmatio-dev # TreeQSM's .mat files (Core/QSMMatFile.cxx), in every build
  clang libclang-rt-14-dev) # libFuzzer targets (scripts/fuzz.sh); clang 14 on Debian 12
vtk=(libvtk9-dev)
paraview=(paraview-dev python3-paraview qtbase5-dev qttools5-dev libqt5svg5-dev libqt5opengl5-dev
  qtxmlpatterns5-dev-tools)

have() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

missing=()
case "$sdk" in
  vtk) wanted=("${common[@]}" "${vtk[@]}") ;;
  paraview) wanted=("${common[@]}" "${paraview[@]}") ;;
  *) echo "usage: $0 [vtk|paraview]" >&2; exit 2 ;;
esac
for p in "${wanted[@]}"; do have "$p" || missing+=("$p"); done
if [ "$sdk" = vtk ] && have python3-paraview; then
  # python3-paraview blocks python3-vtk9, which libvtk9-dev needs.
  $SUDO apt-get remove -y -qq python3-paraview paraview-dev paraview >/dev/null
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing: ${missing[*]}"
  $SUDO apt-get update -qq
  # The VTK side was verified with Debian's recommended packages, the ParaView
  # side without them (they would pull in the whole ParaView GUI stack).
  recommends=()
  [ "$sdk" = paraview ] && recommends=(--no-install-recommends)
  $SUDO apt-get install -y -qq "${recommends[@]}" "${missing[@]}" >/dev/null
fi
# Khronos glTF-Validator (npm gltf-validator), run by Node in the glTF export tests: into the
# project's git-ignored build-tools/, once; without npm or the registry that test is skipped.
if [ "$sdk" = vtk ] && command -v npm >/dev/null; then
  tools="$(cd "$(dirname "$0")/.." && pwd)/build-tools"
  if [ ! -f "$tools/node_modules/gltf-validator/package.json" ]; then
    echo "== installing gltf-validator into $tools"
    mkdir -p "$tools"
    npm install --prefix "$tools" --no-audit --no-fund --silent gltf-validator@2.0.0-dev.3.10 ||
      echo "== warning: gltf-validator not installed (no npm registry?): the CLI.Export.Validator.* tests will be skipped" >&2
  fi
fi
echo "== $sdk SDK ready"

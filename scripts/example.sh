#!/usr/bin/env bash
# Builds and runs the main example, examples/arm_mirroring.cpp: learns the thesis's
# arm-mirroring interaction, replays it at five speeds, prints the error tables and writes
# SVG plots into out/arm_mirroring (or the folder given as the first argument).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/scripts/setup.sh"

out=${1:-"$root/out/arm_mirroring"}
cmake -S "$root" -B "$root/build/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DDUET_BUILD_TESTS=OFF -DDUET_BUILD_BENCHMARKS=OFF -DDUET_BUILD_DOCS=OFF \
  -DDUET_BUILD_EXAMPLES=ON -DDUET_INSTALL=OFF >/dev/null
cmake --build "$root/build/example" --target arm_mirroring
"$root/build/example/examples/arm_mirroring" --out "$out"

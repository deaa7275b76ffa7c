#!/usr/bin/env bash
# Builds and runs every test: with g++ (also checking that every public header compiles on
# its own, building the benchmarks, and building the Doxygen docs with warnings as errors),
# then with clang++ under AddressSanitizer + UndefinedBehaviorSanitizer (also running each
# libFuzzer target for 30 s). Warnings are errors.
# Build trees go to build/<name>; DUET_DATA names the reference-data folder
# (default ../shared/data beside the checkout).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/scripts/setup.sh"
jobs=$(nproc)
export DUET_DATA=${DUET_DATA:-"$root/../shared/data"}

run() {  # run NAME CMAKE-ARGS...: configure, build and test one build tree
  local name=$1
  shift
  local dir="$root/build/$name"
  echo "== duet: $name build"
  cmake -S "$root" -B "$dir" -G Ninja -DDUET_WERROR=ON "$@" >/dev/null
  cmake --build "$dir" -j "$jobs"
  if [[ $name == gcc ]]; then
    cmake --build "$dir" -j "$jobs" --target all_verify_interface_header_sets
    cmake --build "$dir" --target docs
  fi
  echo "== duet: $name tests"
  ctest --test-dir "$dir" -j "$jobs" --output-on-failure --timeout 600
}

# Debug information is line tables only (-g1): full -g makes the heavy test files compile
# about a third slower, and CI has 90 minutes for both builds.
run gcc -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DCMAKE_VERIFY_INTERFACE_HEADER_SETS=ON -DDUET_BUILD_BENCHMARKS=ON -DDUET_BUILD_DOCS=ON
# clang++ builds under AddressSanitizer + UndefinedBehaviorSanitizer, with the libFuzzer
# targets, each run for DUET_FUZZ_SECONDS (30): one build for both, since CI has 90 minutes.
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
run sanitize -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
  -DCMAKE_CXX_FLAGS="$sanitize" -DCMAKE_EXE_LINKER_FLAGS="$sanitize" \
  -DDUET_BUILD_BENCHMARKS=OFF -DDUET_BUILD_DOCS=OFF -DDUET_BUILD_FUZZERS=ON
echo "== duet: all builds passed"

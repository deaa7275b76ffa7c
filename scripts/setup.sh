#!/usr/bin/env bash
# Installs the Debian packages duet's build, tests, examples and docs need, if any is missing.
# Sourced by scripts/example.sh and scripts/test.sh; safe to run on its own.
set -euo pipefail

duet_packages=(g++ clang cmake ninja-build libeigen3-dev libnanoflann-dev libspectra-dev
               libgtest-dev libbenchmark-dev libcli11-dev libtomlplusplus-dev libsqlite3-dev
               libclang-rt-14-dev doxygen)

duet_missing=()
for package in "${duet_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    duet_missing+=("$package")
done

if ((${#duet_missing[@]} > 0)); then
  echo "duet: installing ${duet_missing[*]}"
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "duet: need root or sudo to install ${duet_missing[*]}" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${duet_missing[@]}"
fi

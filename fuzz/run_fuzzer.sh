#!/usr/bin/env bash
# run_fuzzer.sh FUZZER SECONDS WORK-DIR SEED-DIR...: runs one libFuzzer target for SECONDS.
# New inputs and any crash, leak or timeout reproducer go to WORK-DIR; the seed folders are only
# read. A seed folder "data:NAME" is NAME inside the reference data (DUET_DATA, else
# DUET_DATA_DEFAULT); when it is missing the run has no seeds, unless DUET_REQUIRE_DATA=1.
# The exit status is the fuzzer's: non-zero when it found anything.
set -euo pipefail
fuzzer=$1 seconds=$2 work=$3
shift 3
seeds=()
for seed in "$@"; do
  if [[ $seed == data:* ]]; then
    seed="${DUET_DATA:-${DUET_DATA_DEFAULT:-}}/${seed#data:}"
    if [[ ! -d $seed ]]; then
      [[ ${DUET_REQUIRE_DATA:-0} == 1 ]] && { echo "run_fuzzer: no reference data at $seed" >&2; exit 1; }
      echo "run_fuzzer: no reference data at $seed; fuzzing without those seeds"
      continue
    fi
  fi
  seeds+=("$seed")
done
mkdir -p "$work/corpus" "$work/artifacts"
"$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" "$work/corpus" "${seeds[@]}"

#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (ASan + UBSan) in build-fuzz/ and runs
# each for SECONDS, seeded from tests/data (and configs/, models/ for the configs). The corpus
# grows in build-fuzz/corpus/NAME across runs; a crash, hang (> 10 s), leak or sanitizer report
# lands in build-fuzz/findings/NAME/ and the script exits 1. At the end: executions, coverage
# (cov = edges, ft = features) and corpus size per harness.
# Usage: scripts/fuzz.sh SECONDS [HARNESS…]   (default: all six)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/fuzz.sh SECONDS [HARNESS...]}
shift
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(scenario_json geojson cvrplib plan_json model_config training_config)
scripts/install-deps.sh --fuzz
build=${FUZZ_BUILD:-build-fuzz}
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DAUTOWPT_FUZZ=ON -DAUTOWPT_WITH_TORCH=OFF \
  -DAUTOWPT_BUILD_TESTS=OFF -DAUTOWPT_BUILD_BENCH=OFF > /dev/null
cmake --build "$build" -j"$(nproc)" --target $(printf 'fuzz_%s ' "${harnesses[@]}") > /dev/null

# Seeds: the files each reader is meant for, good and bad.
seed() {
  local name=$1; shift
  mkdir -p "$build/corpus/$name"
  for f in "$@"; do [ -f "$f" ] && cp "$f" "$build/corpus/$name/seed-$(basename "$f")"; done
  return 0
}
shopt -s nullglob
seed scenario_json tests/data/good/small.json tests/data/good/huge-hover-energy.json examples/*.json tests/data/bad/[!pg]*.json tests/data/bad/geodetic-*.json
seed geojson tests/data/bad/*.geojson fuzz/seeds/geojson/*.geojson examples/*.geojson
seed cvrplib tests/data/bad/*.vrp bench/data/cvrplib/*.vrp
seed plan_json tests/data/good/small-plan.json tests/data/bad/plan-*.json
seed model_config fuzz/seeds/model_config/*.json
seed training_config configs/*.json models/*/training/*.json lab/ablation/*.json

status=0
summary=()
for name in "${harnesses[@]}"; do
  mkdir -p "$build/findings/$name"
  log="$build/findings/$name.log"
  echo "fuzz_$name: $seconds s"
  if ! "$build/fuzz/fuzz_$name" "$build/corpus/$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/findings/$name/" > "$log" 2>&1; then
    echo "fuzz_$name: FINDING, see $log and $build/findings/$name/"
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[^ ]*\).*/\1/p' <<< "$last")
  summary+=("$(printf '%-22s %12s %8s %8s %14s' "fuzz_$name" "$runs" "$cov" "$ft" "$corp")")
done
printf '%-22s %12s %8s %8s %14s\n' harness executions cov ft corpus
printf '%s\n' "${summary[@]}"
exit $status

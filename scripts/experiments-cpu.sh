#!/usr/bin/env bash
# Issue 15: the four experiments at the cpu budget on this machine, one LibTorch thread, in
# runs/experiments/NAME (resumable: rerun the script and each continues where it stopped).
# Usage: scripts/experiments-cpu.sh [NAME…]   (default: trainers attention battery field)
set -euo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_NUM_THREADS=1
# AUTOWPT_BIN: a copy of the binary (and its plugin beside it), so a rebuild cannot change a long run midway.
bin=${AUTOWPT_BIN:-build/src/cli/autowpt}
names=("$@")
[ ${#names[@]} -eq 0 ] && names=(trainers attention battery field)
mkdir -p runs/experiments
for name in "${names[@]}"; do
  out=runs/experiments/$name
  if [ -f "$out/experiment.json" ]; then
    "$bin" experiment "$name" --budget cpu --threads 1 --out "$out" --resume
  else
    "$bin" experiment "$name" --budget cpu --threads 1 --out "$out"
  fi
done

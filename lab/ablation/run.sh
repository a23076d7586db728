#!/usr/bin/env bash
# The stage-7 ablation at equal budget (lab/ablation/README.md): every arm continues the stage-6 model
# (tests/data/atom-paper-stage6-v1.pt; for imitation-then-tenma, the imitation run's model,
# runs/cpu-local-imitation/model.pt from lab/ablation/imitation-first.json) for 60 epochs × 256
# instances, one thread. Resumable: rerun the script and each arm continues from its checkpoint
# under the config stored in it (a finished arm just says so).
# Usage: lab/ablation/run.sh [ARM…]   (default: every config in lab/ablation/)
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1
# AUTOWPT_BIN: a copy of the binary (and its plugin beside it), so a rebuild cannot change a long run midway.
bin=${AUTOWPT_BIN:-build/src/cli/autowpt}
arms=("$@")
if [ ${#arms[@]} -eq 0 ]; then
  for f in imitation-then-tenma pomo tenma-starts tenma-varied-uavs tenma; do arms+=("$f"); done
fi
for arm in "${arms[@]}"; do
  out=runs/ablation/$arm
  if [ -f "$out/checkpoint.pt" ]; then
    "$bin" train --out "$out" --threads 1 --resume
  else
    mkdir -p runs/ablation
    "$bin" train --config "lab/ablation/$arm.json" --out "$out" --threads 1
  fi
done

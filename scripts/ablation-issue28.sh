#!/usr/bin/env bash
# Issue 28's ablation table (item 5) on bench/eval-set: each way of using the shipped weights and
# each campaign model, greedy and multistart:16, at N = 100 / 500 / 1000, paired against the
# shipped model with the same decode. About 3 minutes on one thread.
#   scripts/ablation-issue28.sh          plan every arm (bench/ablation-issue28/ARM.csv), then the table
#   scripts/ablation-issue28.sh ARM...   plan those arms again, then the table
#   scripts/ablation-issue28.sh table    the table again from those files
set -euo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_NUM_THREADS=1
AUTOWPT=build/src/cli/autowpt
BENCH=build/bench/bench_atom_quality
OUT=bench/ablation-issue28
mkdir -p "$OUT" runs/ablation-issue28
# arm | model | the decodes' suffix (+split: the optimal split of the decoded order)
arms=(
  "shipped|models/atom-paper.pt|"
  "shipped+split|models/atom-paper.pt|+split"
  "forced|runs/ablation-issue28/forced.pt|"
  "implied|runs/ablation-issue28/implied.pt|"
  "imitation-canonical|campaign/implied/model.pt|"
  "imitation-set4|campaign/implied-set4/model.pt|"
  "imitation-set4-lr3e-4|campaign/implied-set4-lr3e-4/model.pt|"
  "imitation-then-tenma|campaign/tenma-after-imitation/model.pt|"
  "imitation-large|campaign/large/model.pt|"
  "imitation-mixed|campaign/mixed/model.pt|"
  "imitation-mixed-decay|campaign/mixed-decay/model.pt|"
  "self-r1|campaign/self-r1/model.pt|"
  "self-d1|campaign/self-d1/model.pt|"
  "self-d1-decoded|campaign/self-d1-decoded/model.pt|"
  "mixed-decay-then-tenma|campaign/tenma-after-decay/model.pt|"
)
if [[ "${1:-}" != "table" ]]; then
  # Returns that follow from the state, on the shipped weights (such models always split).
  "$AUTOWPT" model set models/atom-paper.pt returns=forced -o runs/ablation-issue28/forced.pt
  "$AUTOWPT" model set models/atom-paper.pt returns=implied -o runs/ablation-issue28/implied.pt
  for arm in "${arms[@]}"; do
    IFS='|' read -r name model suffix <<< "$arm"
    # Only the arms named on the command line, when some are (ARM...: plan those again).
    if (( $# > 0 )) && [[ " $* " != *" $name "* ]]; then continue; fi
    # A stage not yet run has no model: its arm waits (the table leaves it out).
    if [[ ! -f $model ]]; then echo "skipped: $name (no $model yet)"; continue; fi
    "$BENCH" --model "$model" --decodes "greedy$suffix,multistart:16$suffix" --solvers "" --sizes 100,500,1000 --threads 1 \
      --csv "$OUT/$name.csv" > /dev/null
    echo "planned: $name"
  done
fi
/usr/bin/python3 bench/ablation-issue28/table.py "$OUT" $(for arm in "${arms[@]}"; do name=${arm%%|*}; [[ -f $OUT/$name.csv ]] && echo "$name"; done)

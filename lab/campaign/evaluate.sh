#!/usr/bin/env bash
# The campaign's evaluation table on bench/eval-set (lab/campaign/README.md): each way of using the shipped weights and
# each campaign model, greedy and multistart:16, at N = 100 / 500 / 1000, paired against the
# shipped model with the same decode. About 3 minutes on one thread.
#   lab/campaign/evaluate.sh          plan every arm (lab/campaign/evaluation/ARM.csv), then the table
#   lab/campaign/evaluate.sh ARM...   plan those arms again, then the table
#   lab/campaign/evaluate.sh improve [MODEL...]   --improve 2 at N = 500: savings against each model
#   lab/campaign/evaluate.sh table    the table again from those files
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1
AUTOWPT=build/src/cli/autowpt
BENCH=build/bench/bench_atom_quality
OUT=lab/campaign/evaluation
mkdir -p "$OUT" runs/campaign-evaluation
lab/campaign/run.sh restore > /dev/null  # the campaign's models, from git history
# arm | model | the decodes' suffix (+split: the optimal split of the decoded order)
arms=(
  "shipped|models/atom-paper/model.pt|"
  "shipped+split|models/atom-paper/model.pt|+split"
  "forced|runs/campaign-evaluation/forced.pt|"
  "implied|runs/campaign-evaluation/implied.pt|"
  "imitation-canonical|runs/campaign/implied/model.pt|"
  "imitation-set4|runs/campaign/implied-set4/model.pt|"
  "imitation-set4-lr3e-4|runs/campaign/implied-set4-lr3e-4/model.pt|"
  "imitation-then-tenma|runs/campaign/tenma-after-imitation/model.pt|"
  "imitation-large|runs/campaign/large/model.pt|"
  "imitation-mixed|runs/campaign/mixed/model.pt|"
  "imitation-mixed-decay|runs/campaign/mixed-decay/model.pt|"
  "self-r1|runs/campaign/self-r1/model.pt|"
  "self-d1|runs/campaign/self-d1/model.pt|"
  "self-d1-decoded|runs/campaign/self-d1-decoded/model.pt|"
  "mixed-decay-then-tenma|runs/campaign/tenma-after-decay/best.pt|"  # its config selects by the average of five epochs
  "mixed-decay-then-tenma-2|runs/campaign/tenma-after-decay-2/best.pt|"  # 40 epochs more of the same
  "shipped-then-tenma|runs/campaign/tenma-shipped/best.pt|"  # the same RL recipe from the shipped model
)
if [[ "${1:-}" == "improve" ]]; then
  # The campaign's third target: `plan --solver atom --improve 2` against `--solver savings --improve 2`
  # at N = 500 (the CLI as a user runs it, seed 1, one thread), paired against savings. About 2.5 s
  # an instance: 3 minutes for the 3 arms. The arms: savings, then MODEL... (default: the shipped one).
  shift
  models=("${@:-models/atom-paper/model.pt}")
  names=(improve2-savings)
  for model in "" "${models[@]}"; do
    if [[ -z $model ]]; then name=improve2-savings; args=(--solver savings)
    else name=improve2-$(basename "$(dirname "$model")"); [[ $model == models/atom-paper/model.pt ]] && name=improve2-shipped
      args=(--solver atom --model "$model" --threads 1); names+=("$name"); fi
    echo "instance,n,planner,energy_j,uavs,reference_energy_j,reference_uavs,gap,seconds" > "$OUT/$name.csv"
    for scenario in bench/eval-set/scenarios/paper-n500-*.json; do
      instance=$(basename "$scenario" .json)
      start=$(date +%s%N)
      "$AUTOWPT" plan "$scenario" "${args[@]}" --improve 2 --seed 1 -o runs/campaign-evaluation/plan.json > /dev/null 2>&1
      milliseconds=$(( ($(date +%s%N) - start) / 1000000 ))
      /usr/bin/python3 -c 'import json, sys
plan, reference = (json.load(open(f)) for f in sys.argv[1:3])
e, r = plan["total_energy_j"], reference["total_energy_j"]
u, ru = plan["uav_count"], reference["uav_count"]
print(f"{sys.argv[3]},500,plan:improve-2,{e:.3f},{u},{r:.3f},{ru},{e / r - 1:.6f},{int(sys.argv[4]) / 1000:.2f}")' \
        runs/campaign-evaluation/plan.json "bench/eval-set/references/$instance.json" "$instance" "$milliseconds" >> "$OUT/$name.csv"
    done
    echo "planned: $name"
  done
  /usr/bin/python3 lab/campaign/evaluation/table.py "$OUT" "${names[@]}"
  exit 0
fi
if [[ "${1:-}" != "table" ]]; then
  # Returns that follow from the state, on the shipped weights (such models always split).
  "$AUTOWPT" model set models/atom-paper/model.pt returns=forced -o runs/campaign-evaluation/forced.pt
  "$AUTOWPT" model set models/atom-paper/model.pt returns=implied -o runs/campaign-evaluation/implied.pt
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
/usr/bin/python3 lab/campaign/evaluation/table.py "$OUT" $(for arm in "${arms[@]}"; do name=${arm%%|*}; [[ -f $OUT/$name.csv ]] && echo "$name"; done)

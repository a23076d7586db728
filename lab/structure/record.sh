#!/usr/bin/env bash
# What the planners, the decoders, the environment and a short training do, recorded so that a
# change of structure (one environment, one decode dispatch: issue 47) can be shown to change
# nothing. Every plan is written without its clock reading (compute_ms), every training log
# without its seconds column; the rest must be identical, bit for bit (env.txt prints the
# storage and battery shares to the last bit: say why where an arithmetic change moves them).
#   lab/structure/record.sh OUT        record into OUT (a few minutes, one thread)
#   diff -r BEFORE AFTER               the proof: no output means no change
# Set: the two examples, the tests' good scenarios, the first 10 / 5 / 5 scenarios of N = 100 /
# 500 / 1000 of bench/eval-set; planners nearest, savings, savings and auto with a fixed
# iteration count, the shipped atom model under every decode form, and four small models trained
# here from fixed seeds (atom with implied returns, a local term and return context; pn, gnn, gpn; pn with area
# attention, which decodes by the batched step loop; pomo; imitation)
# whose training logs are recorded too; a Python Env rollout of the nearest allowed node.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:?usage: lab/structure/record.sh OUT}
AUTOWPT=${AUTOWPT_BINARY:-build/src/cli/autowpt}
export OPENBLAS_NUM_THREADS=1 AUTOWPT_PROGRESS=never
rm -rf "$OUT"
mkdir -p "$OUT/plans" "$OUT/training" "$OUT/models"
strip_plan() {  # plan JSON without its clock reading and with OUT's path left out of the model's, keys sorted
  /usr/bin/python3 -c 'import json,sys; p=json.load(open(sys.argv[1])); p.pop("compute_ms",None); p["model"]=p.get("model","").replace(sys.argv[3],"OUT"); json.dump(p,open(sys.argv[2],"w"),indent=0,sort_keys=True)' "$1" "$2" "$OUT"
}
plan() {  # plan NAME SCENARIO ARGS...
  local name=$1 scenario=$2; shift 2
  "$AUTOWPT" plan "$scenario" --threads 1 -o "$OUT/plans/raw.json" "$@" > /dev/null
  strip_plan "$OUT/plans/raw.json" "$OUT/plans/$name.json"
}

# Four small models from fixed seeds (the smoke sizes), each through a different path.
train() {  # train NAME JSON-OVERRIDES
  local name=$1 overrides=$2
  /usr/bin/python3 - "$overrides" "$OUT/models/$name.json" <<'PY'
import json, sys
config = json.load(open("configs/smoke.json"))
config.update({"epochs": 3, "pool_size": 24, "n_min": 8, "n_max": 20, "validation_n": 16})
extra = json.loads(sys.argv[1])
config["model"].update(extra.pop("model", {}))
config.update(extra)
json.dump(config, open(sys.argv[2], "w"))
PY
  "$AUTOWPT" train --config "$OUT/models/$name.json" --out "$OUT/models/$name" --threads 1 > /dev/null
  cut -d, -f1,3- "$OUT/models/$name/log.csv" > "$OUT/training/$name.csv"  # the seconds column dropped
}
train atom-implied '{"model": {"returns": "implied", "local_term": "log", "return_context": true}, "trainer": "tenma"}'
train pn '{"model": {"designer": "pn"}, "trainer": "reinforce"}'
train gnn '{"model": {"designer": "gnn"}, "trainer": "ac"}'
train gpn '{"model": {"designer": "gpn"}, "trainer": "a2c"}'
# Area attention has no row path: this one decodes by the batched step loop even on the CPU.
train pn-area '{"model": {"designer": "pn", "attention": "area"}, "trainer": "reinforce"}'
# The other two trainers: pomo's multi-start, and imitation of a teacher with held-out labels,
# DAgger and random symmetries (its labels are built first, by savings + a little local search).
train pomo '{"trainer": "pomo", "starts": 4}'
train imitation '{"trainer": "imitation", "label_pool": 32, "teacher_iterations": 5, "heldout_labels": 6, "dagger_weight": 0.3, "label_symmetries": true}'

scenarios=(examples/paper-500.json examples/field-125.json tests/data/good/small.json tests/data/good/huge-hover-energy.json)
for n in 100 500 1000; do
  count=$([[ $n == 100 ]] && echo 10 || echo 5)
  while read -r f; do scenarios+=("bench/eval-set/scenarios/$f"); done < <(ls bench/eval-set/scenarios | grep "^paper-n$n-" | sort | head -"$count")
done
for s in "${scenarios[@]}"; do
  key=$(basename "$s" .json)
  plan "$key.nearest" "$s" --solver nearest
  plan "$key.savings" "$s" --solver savings
  plan "$key.savings+200" "$s" --solver savings --improve-iterations 200
  plan "$key.auto+200" "$s" --solver auto --improve-iterations 200
  plan "$key.atom.greedy" "$s" --solver atom
  n=$(/usr/bin/python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["iotds"]))' "$s")
  if (( n <= 500 )); then  # every decode form where it is quick
    for decode in sample:4 aug:4 multistart:4 greedy+reencode greedy+split multistart:4+resolve:2 aug:2+multistart:2; do
      plan "$key.atom.$decode" "$s" --solver atom --decode "$decode" --seed 7
    done
    for m in atom-implied pn gnn gpn pn-area; do  # (pomo and imitation train atoms: their logs are the record)
      designer=${m%%-*}
      for decode in greedy sample:4 multistart:4; do
        plan "$key.$m.$decode" "$s" --solver "$designer" --model "$OUT/models/$m/model.pt" --decode "$decode" --seed 7
      done
    done
  fi
done
rm -f "$OUT/plans/raw.json"

# Python's Env: the nearest allowed node at every step, its masks and rewards.
PYTHONPATH=build/python /usr/bin/python3 - "$OUT/env.txt" "${scenarios[@]:0:8}" <<'PY'
import sys
import numpy as np
import autowpt
lines = []
for path in sys.argv[2:]:
    env = autowpt.Env([autowpt.Scenario.load(path)])
    obs, steps, reward = env.reset(), 0, None
    while not obs["done"][0]:
        mask = obs["action_mask"][0].astype(bool)
        d = np.linalg.norm(obs["locs"][0] - obs["locs"][0][obs["current_node"][0]], axis=1)
        d[~mask] = np.inf
        if mask[1:].any():
            d[0] = np.inf  # return only when no IoTD may be chosen
        obs, reward, done = env.step(np.array([int(np.argmin(d))]))
        steps += 1
        lines.append(f"{path} {steps} {int(mask.sum())} {obs['storage_left'][0]!r} {obs['battery_left'][0]!r}")
    lines.append(f"{path} reward {reward[0]!r}")
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
PY
rm -rf "$OUT"/models/*/  # the models themselves are large and not what is compared
echo "recorded $(ls "$OUT/plans" | wc -l) plans, $(ls "$OUT/training" | wc -l) training logs and an Env rollout in $OUT"

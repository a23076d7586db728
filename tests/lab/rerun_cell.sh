#!/usr/bin/env bash
# lab/experiments.sh as documented (docs/experiments.md, "Rerunning"), on a smoke experiment of
# two training seeds: `cell NAME CELL` retrains a cell whose results were deleted to the same
# rows (the seconds column aside), `cell NAME CELL SEED` one seed; a finished experiment named
# to `run` and an unknown cell are refused with exit 2, not skipped.
set -euo pipefail
root=$1
binary=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export EXPERIMENTS_DIR=$work AUTOWPT_BINARY=$binary OPENBLAS_NUM_THREADS=1
"$binary" experiment trainers --out "$work/trainers" --budget smoke --seeds 2 --threads 1 > /dev/null
rows() { cut -d, -f1-14 "$1" | sort; }  # every field but the seconds
before=$(rows "$work/trainers/results.csv")
gnn_first=$(rows "$work/trainers/cells/gnn-tenma/results.csv")
seed=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["training_seeds"][1])' "$work/trainers/experiment.json")
gnn_second=$(rows "$work/trainers/cells/gnn-tenma/seed-$seed/results.csv")

stamp=$work/stamp
touch "$stamp"
sleep 1
"$root/lab/experiments.sh" cell trainers gnn-tenma > "$work/out" 2>&1
# Retrained, not kept: both seeds' rows and models were written again.
for f in cells/gnn-tenma/results.csv "cells/gnn-tenma/seed-$seed/results.csv" cells/gnn-tenma/best.pt; do
  [[ $work/trainers/$f -nt $stamp ]] || { echo "$f was not written again"; exit 1; }
done
[[ ! $work/trainers/cells/pn-ac/results.csv -nt $stamp ]] || { echo "another cell was rerun too"; exit 1; }
[[ $(rows "$work/trainers/cells/gnn-tenma/results.csv") == "$gnn_first" ]] || { echo "the cell's first seed gave other rows"; exit 1; }
[[ $(rows "$work/trainers/cells/gnn-tenma/seed-$seed/results.csv") == "$gnn_second" ]] || { echo "the cell's second seed gave other rows"; exit 1; }
[[ $(rows "$work/trainers/results.csv") == "$before" ]] || { echo "the experiment's rows changed"; exit 1; }

"$root/lab/experiments.sh" cell trainers pn-ac "$seed" > "$work/out" 2>&1
[[ -f $work/trainers/cells/pn-ac/seed-$seed/results.csv ]] || { echo "one seed was not rerun"; exit 1; }
[[ $(rows "$work/trainers/results.csv") == "$before" ]] || { echo "one seed's rerun changed the rows"; exit 1; }

for refused in "run trainers" "cell trainers no-such-cell" "cell trainers gnn-tenma 999" "run no-such-experiment"; do
  set +e
  # shellcheck disable=SC2086
  "$root/lab/experiments.sh" $refused > "$work/out" 2>&1
  code=$?
  set -e
  [[ $code == 2 ]] || { echo "'$refused' gave exit $code, not 2: $(cat "$work/out")"; exit 1; }
  [[ $(wc -l < "$work/out") == 1 ]] || { echo "'$refused' did not say one line: $(cat "$work/out")"; exit 1; }
done
echo "ok"

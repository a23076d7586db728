#!/usr/bin/env bash
# The paper's experiments again at the cpu budget with 3 training seeds, in one niced background
# job of one thread, continued where the last machine stopped (docs/experiments.md, "Rerunning").
#   lab/experiments.sh                 run (or continue) the experiments listed in lab/rerun.txt
#   lab/experiments.sh run NAME...     run (or continue) these: attention, trainers, battery, field
#                                          (a finished one is refused: rerun a cell, or remove its folder)
#   lab/experiments.sh cell NAME CELL [SEED]   rerun one cell of a finished experiment (every
#                                          training seed, or one), from its seeds to the same rows,
#                                          then its tables again; works from a fresh clone
#                                          (results/NAME is copied to runs/experiments/NAME first)
#   lab/experiments.sh snapshot        copy what is finished into the tree to commit: a finished
#                                          experiment replaces results/NAME/; one under way goes to
#                                          results/in-progress/NAME/ (its finished seeds, no model
#                                          files), from which a fresh machine continues it
#   EXPERIMENT_JOBS=K                  K seeds at once, a process of one thread each
#   EXPERIMENT_BUDGET=long             the long budget (train until validation stops falling) in
#                                          runs/experiments-long, snapshots to results/NAME-long
#   EXPERIMENT_CELLS=a,b,...           only these cells, in this order (a later run may add cells, also to a
#                                          finished experiment, whose tables are then made again)
# A seed whose training was under way when the machine stopped starts again (a few minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
AUTOWPT=${AUTOWPT_BINARY:-build/src/cli/autowpt}
BUDGET=${EXPERIMENT_BUDGET:-cpu}
case $BUDGET in cpu) SUFFIX= ;; long) SUFFIX=-long ;; *) echo "lab/experiments.sh: EXPERIMENT_BUDGET is cpu or long, not $BUDGET" >&2; exit 2 ;; esac
RUN=${EXPERIMENTS_DIR:-runs/experiments$SUFFIX}  # EXPERIMENTS_DIR: elsewhere (the tests)
CELLS=${EXPERIMENT_CELLS:-}
KNOWN="attention trainers battery field"
NAMES=${EXPERIMENTS:-$({ grep -v '^#' lab/rerun.txt || true; } | xargs)}
command=${1:-run}
if [[ $command == run && $# -gt 1 ]]; then shift; NAMES="$*"; fi
for name in $NAMES; do
  [[ " $KNOWN " == *" $name "* ]] || { echo "lab/experiments.sh: $name is not an experiment (known: $KNOWN)" >&2; exit 2; }
done
# Seeds trained at once, one thread each (EXPERIMENT_JOBS=2 when no campaign stage uses the other core).
JOBS=${EXPERIMENT_JOBS:-1}
mkdir -p "$RUN"
# The small files of a folder (no model or checkpoint: they would not travel), with its layout.
copy_small() {
  local from=$1 to=$2
  (cd "$from" && find . -type f ! -name '*.pt' ! -name '.autowpt.lock' -print0) |
    while IFS= read -r -d '' f; do mkdir -p "$to/$(dirname "$f")"; cp "$from/$f" "$to/$f"; done
}
# The cells an experiment folder runs, comma-separated, in its order.
cells_of() { python3 -c 'import json,sys; print(",".join(json.load(open(sys.argv[1]))["cells"]))' "$1"; }
export -f cells_of  # for the background job below
if [[ $command == cell ]]; then
  name=${2:-}; cell=${3:-}; seed=${4:-}
  [[ -n $name && -n $cell ]] || { echo "usage: lab/experiments.sh cell NAME CELL [SEED]" >&2; exit 2; }
  [[ " $KNOWN " == *" $name "* ]] || { echo "lab/experiments.sh: $name is not an experiment (known: $KNOWN)" >&2; exit 2; }
  dir=$RUN/$name
  if [[ ! -f $dir/experiment.json ]]; then
    [[ -f results/$name$SUFFIX/experiment.json ]] || { echo "lab/experiments.sh: no $dir and no results/$name$SUFFIX to start from" >&2; exit 2; }
    copy_small "results/$name$SUFFIX" "$dir"
  fi
  grep -q "\"$cell\"" "$dir/experiment.json" || { echo "lab/experiments.sh: $cell is not a cell of $name (see $dir/experiment.json)" >&2; exit 2; }
  seeds=$(python3 -c 'import json,sys; print(" ".join(str(s) for s in json.load(open(sys.argv[1])).get("training_seeds", [])))' "$dir/experiment.json")
  first=${seeds%% *}
  folders=()
  for s in $seeds; do
    [[ -z $seed || $seed == "$s" ]] || continue
    if [[ $s == "$first" ]]; then folders+=("$dir/cells/$cell"); else folders+=("$dir/cells/$cell/seed-$s"); fi
  done
  [[ ${#folders[@]} -gt 0 ]] || { echo "lab/experiments.sh: $seed is not a training seed of $name (its seeds: $seeds)" >&2; exit 2; }
  for f in "${folders[@]}"; do rm -f "$f/results.csv" "$f"/*.pt; done
  [[ -x $AUTOWPT ]] || make build-cli
  export OPENBLAS_NUM_THREADS=1
  budget=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["budget"])' "$dir/experiment.json")
  echo "rerunning $name / $cell (${seed:-every seed}) in $dir"
  cells=$(cells_of "$dir/experiment.json")
  exec nice -n 10 "$AUTOWPT" experiment "$name" --out "$dir" --budget "$budget" --seeds "$(wc -w <<< "$seeds")" --cells "$cells" --threads 1 --resume
fi
if [[ $command == snapshot ]]; then
  for name in $NAMES; do
    dir=$RUN/$name
    [[ -f $dir/experiment.json ]] || continue
    # Finished: its tables are there and newer than its definition (cells added since rewrite it).
    if [[ -f $dir/table.md && $dir/table.md -nt $dir/experiment.json ]]; then
      # A README written for the committed results travels with the new ones.
      if [[ -f results/$name$SUFFIX/README.md && ! -f $dir/README.md ]]; then cp "results/$name$SUFFIX/README.md" "$dir/"; fi
      rm -rf "results/$name$SUFFIX" "results/in-progress/$name$SUFFIX"
      copy_small "$dir" "results/$name$SUFFIX"
      # The best cell's first-seed model, which the README's field map and tables rest on (not for
      # the long budget's reruns: the tree stays under 40 MB, and lab/experiments.sh cell retrains it).
      best=$(grep -o '"best_cell": "[^"]*"' "$dir/summary.json" | head -1 | sed 's/.*: "//; s/"$//')
      if [[ -z $SUFFIX && -n $best && -f $dir/cells/$best/best.pt ]]; then cp "$dir/cells/$best/best.pt" "results/$name$SUFFIX/cells/$best/"; fi
      echo "snapshot: results/$name$SUFFIX (finished)"
    else
      rm -rf "results/in-progress/$name$SUFFIX"
      mkdir -p "results/in-progress/$name$SUFFIX"
      cp "$dir"/experiment.json "results/in-progress/$name$SUFFIX/"
      if [[ -f $dir/provenance.json ]]; then cp "$dir/provenance.json" "results/in-progress/$name$SUFFIX/"; fi
      # Only what is finished: a seed's folder with its results.csv.
      find "$dir/cells" -name results.csv | while read -r f; do
        seed=$(dirname "$f")
        rel=${seed#"$dir"/}
        mkdir -p "results/in-progress/$name$SUFFIX/$rel"
        for g in results.csv log.csv config.json training.png; do
          # What the committed results already hold (a grown experiment's first cells) stays there.
          if [[ -f results/$name$SUFFIX/$rel/$g ]] && cmp -s "$seed/$g" "results/$name$SUFFIX/$rel/$g"; then continue; fi
          if [[ -f $seed/$g ]]; then cp "$seed/$g" "results/in-progress/$name$SUFFIX/$rel/"; fi
        done
      done
      echo "snapshot: results/in-progress/$name$SUFFIX ($(find "results/in-progress/$name$SUFFIX/cells" -name results.csv | wc -l) seeds and yardsticks finished)"
    fi
  done
  exit 0
fi
[[ $command == run ]] || { echo "usage: lab/experiments.sh [run NAME... | cell NAME CELL [SEED] | snapshot]" >&2; exit 2; }
if [[ -z $NAMES ]]; then
  echo "lab/experiments.sh: lab/rerun.txt lists no experiment: name them (lab/experiments.sh run NAME..., known: $KNOWN)" >&2
  exit 2
fi
for name in $NAMES; do
  # Finished: its tables are there and newer than its definition (cells added since make it unfinished).
  if [[ -f $RUN/$name/table.md && $RUN/$name/table.md -nt $RUN/$name/experiment.json ]]; then
    # EXPERIMENT_CELLS naming cells it has not run grows a finished experiment (its table again at the end).
    if [[ -n $CELLS && $CELLS != "$(cells_of "$RUN/$name/experiment.json")" ]]; then continue; fi
    echo "lab/experiments.sh: $name is finished ($RUN/$name/table.md): rerun a cell (lab/experiments.sh cell $name CELL) or remove $RUN/$name to run it all again" >&2
    exit 2
  fi
done
[[ -x $AUTOWPT ]] || make build-cli
export OPENBLAS_NUM_THREADS=1
# A fresh machine: an experiment under way continues from its committed finished seeds, and one
# that grows (EXPERIMENT_CELLS adds cells) from its committed results.
for name in $NAMES; do
  if [[ ! -d $RUN/$name && -f results/in-progress/$name$SUFFIX/experiment.json ]]; then
    # A grown one: its committed results first, what was under way over them.
    if [[ -f results/$name$SUFFIX/experiment.json ]]; then
      copy_small "results/$name$SUFFIX" "$RUN/$name"
      rm -f "$RUN/$name/table.md"
    fi
    copy_small "results/in-progress/$name$SUFFIX" "$RUN/$name"
  elif [[ ! -d $RUN/$name && -n $CELLS && -f results/$name$SUFFIX/experiment.json ]]; then
    copy_small "results/$name$SUFFIX" "$RUN/$name"
    rm -f "$RUN/$name/table.md"  # made again when the added cells are done
  fi
done
nohup nice -n 10 bash -c '
  for name in '"$NAMES"'; do
    dir='"$RUN"'/$name
    resume=(); [[ -f $dir/experiment.json ]] && resume=(--resume)
    cells='"$CELLS"'
    # A run under way goes on with its own cells unless EXPERIMENT_CELLS adds some.
    if [[ -z $cells && -f $dir/experiment.json ]]; then cells=$(cells_of "$dir/experiment.json"); fi
    chosen=(); [[ -n $cells ]] && chosen=(--cells "$cells")
    '"$AUTOWPT"' experiment "$name" --out "$dir" --budget '"$BUDGET"' --seeds 3 --threads 1 --jobs '"$JOBS"' "${resume[@]}" "${chosen[@]}" || exit 1
  done' >> "$RUN/experiments.log" 2>&1 &
echo "experiments: $NAMES running in the background (log in $RUN/experiments.log)"

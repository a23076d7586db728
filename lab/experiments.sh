#!/usr/bin/env bash
# The paper's experiments again at the cpu budget with 3 training seeds, one
# after another in one niced background job of one thread, continued where the last machine
# stopped.
#   lab/experiments.sh            run (or continue) the experiments of lab/rerun.txt
#                                     (EXPERIMENT_JOBS=K: K seeds at once, a process of one thread each)
#   lab/experiments.sh snapshot   copy what is finished into the tree to commit: a finished
#                                     experiment replaces results/NAME/; one under way goes to
#                                     results/in-progress/NAME/ (its finished seeds, no model
#                                     files), from which a fresh machine continues it
# A seed whose training was under way when the machine stopped starts again (a few minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
AUTOWPT=build/src/cli/autowpt
RUN=runs/experiments
NAMES=${EXPERIMENTS:-$({ grep -v '^#' lab/rerun.txt || true; } | xargs)}
# Seeds trained at once, one thread each (EXPERIMENT_JOBS=2 when no campaign stage uses the other core).
JOBS=${EXPERIMENT_JOBS:-1}
mkdir -p "$RUN"
# The small files of a folder (no model or checkpoint: they would not travel), with its layout.
copy_small() {
  local from=$1 to=$2
  (cd "$from" && find . -type f ! -name '*.pt' ! -name '.autowpt.lock' -print0) |
    while IFS= read -r -d '' f; do mkdir -p "$to/$(dirname "$f")"; cp "$from/$f" "$to/$f"; done
}
if [[ "${1:-}" == "snapshot" ]]; then
  for name in $NAMES; do
    dir=$RUN/$name
    [[ -f $dir/experiment.json ]] || continue
    if [[ -f $dir/table.md ]]; then
      rm -rf "results/$name" "results/in-progress/$name"
      copy_small "$dir" "results/$name"
      # The best cell's first-seed model, which the README's field map and tables rest on.
      best=$(grep -o '"best_cell": "[^"]*"' "$dir/summary.json" | head -1 | sed 's/.*: "//; s/"$//')
      if [[ -n $best && -f $dir/cells/$best/best.pt ]]; then cp "$dir/cells/$best/best.pt" "results/$name/cells/$best/"; fi
      echo "snapshot: results/$name (finished)"
    else
      rm -rf "results/in-progress/$name"
      mkdir -p "results/in-progress/$name"
      cp "$dir"/experiment.json "results/in-progress/$name/"
      if [[ -f $dir/provenance.json ]]; then cp "$dir/provenance.json" "results/in-progress/$name/"; fi
      # Only what is finished: a seed's folder with its results.csv.
      find "$dir/cells" -name results.csv | while read -r f; do
        seed=$(dirname "$f")
        rel=${seed#"$dir"/}
        mkdir -p "results/in-progress/$name/$rel"
        for g in results.csv log.csv config.json training.png; do
          if [[ -f $seed/$g ]]; then cp "$seed/$g" "results/in-progress/$name/$rel/"; fi
        done
      done
      echo "snapshot: results/in-progress/$name ($(find "results/in-progress/$name/cells" -name results.csv | wc -l) seeds and yardsticks finished)"
    fi
  done
  exit 0
fi
[[ -x $AUTOWPT ]] || make build-cli
export OPENBLAS_NUM_THREADS=1
# A fresh machine: an experiment under way continues from its committed finished seeds.
for name in $NAMES; do
  if [[ ! -d $RUN/$name && -f results/in-progress/$name/experiment.json ]]; then copy_small "results/in-progress/$name" "$RUN/$name"; fi
done
nohup nice -n 10 bash -c '
  for name in '"$NAMES"'; do
    dir='"$RUN"'/$name
    [[ -f $dir/table.md ]] && continue
    resume=(); [[ -f $dir/experiment.json ]] && resume=(--resume)
    '"$AUTOWPT"' experiment "$name" --out "$dir" --budget cpu --seeds 3 --threads 1 --jobs '"$JOBS"' "${resume[@]}" || exit 1
  done' >> "$RUN/experiments.log" 2>&1 &
echo "experiments: $NAMES running in the background (log in $RUN/experiments.log)"

#!/usr/bin/env bash
# The imitation campaign (lab/campaign/README.md), continued where the last machine stopped.
#   lab/campaign/run.sh            the training stages named in lab/campaign/stages.txt (at most two:
#                                  one thread each, niced, in the background), each resumed from
#                                  runs/campaign/STAGE/
#   lab/campaign/run.sh restore    only bring back, under runs/campaign/, the label pools and the
#                                  stages' models from the commit that last held them in the tree
#   lab/campaign/run.sh table      the stages' curves so far, one table row per epoch
#   lab/campaign/run.sh sets MODEL [STAGE]   MODEL's greedy energy on each validation set of the
#                                  stage's config (default: the first stage listed), one line a set
#   lab/campaign/run.sh snapshot   copy each stage's log, config and plot into lab/campaign/STAGE/
# Models, checkpoints and label pools are not in the tree (docs/removed-files.md). They are
# restored from git history (commit 4f87529, campaign/) when missing; in a clone without that
# history the labels are rebuilt (lab/campaign/imitation/stage.json: 30 000 teacher plans of
# savings --improve-iterations 500, about 2.3 CPU-hours; lab/campaign/large/stage.json: 6 000 of
# N 400-600, about 1.3 CPU-hours) and a stage's init model must be trained by its own stage first.
set -euo pipefail
cd "$(dirname "$0")/../.."
AUTOWPT=build/src/cli/autowpt
RUN=runs/campaign
HISTORY=4f87529
STAGES=${CAMPAIGN_STAGES:-$({ grep -v '^#' lab/campaign/stages.txt || true; } | xargs)}
mkdir -p "$RUN"
# FILE of the history commit's campaign/ into runs/campaign/, unless a copy is already there.
restore() {
  local from=campaign/$1 to=$RUN/${2:-$1}
  [[ -f $to ]] && return 0
  git cat-file -e "$HISTORY:$from" 2> /dev/null || return 0
  mkdir -p "$(dirname "$to")"
  if [[ $from == *.gz ]]; then git show "$HISTORY:$from" | gunzip -c > "$to"; else git show "$HISTORY:$from" > "$to"; fi
}
for pool in labels labels-large labels-self-d1 labels-self-r1; do restore "$pool.csv.gz" "$pool.csv"; done
# A model teacher's pool names its teacher beside it (PATH.teacher); the pool is refused without it.
for teacher in lab/campaign/labels-*.csv.teacher; do
  [[ -f $RUN/$(basename "$teacher") ]] || cp "$teacher" "$RUN/"
done
for stage in lab/campaign/*/stage.json; do
  name=$(basename "$(dirname "$stage")")
  for f in model.pt best.pt teacher.pt checkpoint.pt; do restore "$name/$f"; done
done
if [[ "${1:-}" == "restore" ]]; then echo "campaign: restored under $RUN"; exit 0; fi
if [[ "${1:-}" == "table" ]]; then
  # The README's curve: each stage's epochs with label passes, hours of its one thread so far, held-out loss
  # and validation energy against the start (the shipped weights under implied returns plan
  # 85 731 J on the same sets: 200 × N = 100 and 40 × N = 300, weighted by count).
  echo "| stage | epoch | label passes | hours (1 thread) | held-out loss | validation (J) | vs start | UAVs |"
  echo "|---|---|---|---|---|---|---|---|"
  for stage in $STAGES; do
    log=$RUN/$stage/log.csv
    [[ -f $log ]] || log=lab/campaign/$stage/log.csv
    [[ -f $log ]] || continue
    pool=$(grep -o '"pool_size": [0-9]*' "lab/campaign/$stage/stage.json" | grep -o '[0-9]*$')
    # The start's figure holds for the two sets above only (large.json adds N = 500).
    start=0
    if grep -q '"validation_sets": \[\[200, 100\], \[40, 300\]\]' "lab/campaign/$stage/stage.json"; then start=85731; fi
    awk -F, -v stage="$stage" -v pool="$pool" -v start="$start" 'NR > 1 { t += $2; vs = start > 0 ? sprintf("%+.1f %%", 100 * ($10 / start - 1)) : "—"
      printf "| %s | %d | %d | %.2f | %.3f | %.0f | %s | %.2f |\n", stage, $1, $1 * pool, t / 3600, $12, $10, vs, $11 }' "$log"
  done
  exit 0
fi
if [[ "${1:-}" == "sets" ]]; then
  # Set k of validation_sets is K instances of N from seed validation_seed + 100000 k (the trainer's).
  model=${2:?usage: lab/campaign/run.sh sets MODEL [STAGE]}
  stage=${3:-${STAGES%% *}}
  [[ -x $AUTOWPT ]] || make build-cli
  python3 -c 'import json, sys
c = json.load(open(sys.argv[1]))
for k, (count, n) in enumerate(c["validation_sets"]): print(count, n, c["validation_seed"] + 100000 * k)' "lab/campaign/$stage/stage.json" |
    while read -r count n seed; do
      OPENBLAS_NUM_THREADS=1 "$AUTOWPT" eval --model "$model" --n "$n" --instances "$count" --seed "$seed" --threads 1 | tail -1
    done
  exit 0
fi
if [[ "${1:-}" == "snapshot" ]]; then
  for stage in $STAGES; do
    [[ -d $RUN/$stage ]] || continue
    for f in log.csv config.json validation.png; do
      if [[ -f $RUN/$stage/$f ]]; then cp "$RUN/$stage/$f" "lab/campaign/$stage/"; fi
    done
  done
  exit 0
fi
[[ -x $AUTOWPT ]] || make build-cli
export OPENBLAS_NUM_THREADS=1
# The labels first (at once when complete; both cores otherwise).
nice -n 10 "$AUTOWPT" train --config lab/campaign/imitation/stage.json --out "$RUN/probe" --labels-only --label-jobs 2 >> "$RUN/labels.log" 2>&1
for stage in $STAGES; do
  # A stage restored from history continues from its checkpoint, with its log and stored config.
  if [[ -f $RUN/$stage/checkpoint.pt && ! -f $RUN/$stage/log.csv ]]; then
    cp "lab/campaign/$stage/log.csv" "lab/campaign/$stage/config.json" "$RUN/$stage/"
  fi
  resume=()
  if [[ -f $RUN/$stage/checkpoint.pt ]]; then resume=(--resume); fi
  nohup nice -n 10 "$AUTOWPT" train --config lab/campaign/$stage/stage.json --out "$RUN/$stage" --threads 1 "${resume[@]}" \
    >> "$RUN/$stage.log" 2>&1 &
  echo "campaign: $stage running in the background (log in $RUN/$stage.log)"
done

#!/usr/bin/env bash
# The model campaign of issue 28, continued where the last machine stopped: one command.
#   scripts/campaign.sh            the training stages named in campaign/stages.txt (at most two:
#                                  one thread each, niced, in the background), each resumed from
#                                  runs/campaign/STAGE/ or from its committed checkpoint
#   scripts/campaign.sh table      the stages' curves so far, as the README's table
#   scripts/campaign.sh sets MODEL [STAGE]   MODEL's greedy energy on each validation set of the
#                                  stage's config (default: the first stage listed), one line a set
#   scripts/campaign.sh snapshot   copy each stage's log, plot and latest model (and with
#                                  --checkpoint its checkpoint and best.pt, 12 MB a stage:
#                                  once a session) into campaign/STAGE/ to commit
# The labels (configs/campaign/imitation.json: 30 000 teacher plans, savings
# --improve-iterations 500; configs/campaign/large.json: 6 000 of N 400-600) are committed
# gzipped; they are rebuilt only if that file is gone (about 2.3 and 1.3 CPU-hours here).
set -euo pipefail
cd "$(dirname "$0")/.."
AUTOWPT=build/src/cli/autowpt
RUN=runs/campaign
STAGES=${CAMPAIGN_STAGES:-$(grep -v '^#' campaign/stages.txt | xargs)}
mkdir -p "$RUN" campaign
# Every committed label pool (campaign/labels*.csv.gz; a pool still being built is a prefix that
# its stage finishes) is unpacked where its config reads it, unless a copy is already there.
for packed in campaign/labels*.csv.gz; do
  [[ -f $packed ]] || continue
  unpacked=$RUN/$(basename "$packed" .gz)
  if [[ ! -f $unpacked ]]; then gunzip -c "$packed" > "$unpacked"; fi
  # A model teacher's pool names its teacher beside it (PATH.teacher); the pool is refused without it.
  teacher=${packed%.gz}.teacher
  if [[ -f $teacher && ! -f $unpacked.teacher ]]; then cp "$teacher" "$unpacked.teacher"; fi
done
if [[ "${1:-}" == "table" ]]; then
  # The README's curve: each stage's epochs with label passes, hours of its one thread so far, held-out loss
  # and validation energy against the start (the shipped weights under implied returns plan
  # 85 731 J on the same sets: 200 × N = 100 and 40 × N = 300, weighted by count).
  echo "| stage | epoch | label passes | hours (1 thread) | held-out loss | validation (J) | vs start | UAVs |"
  echo "|---|---|---|---|---|---|---|---|"
  for stage in $STAGES; do
    log=$RUN/$stage/log.csv
    [[ -f $log ]] || log=campaign/$stage/log.csv
    [[ -f $log ]] || continue
    pool=$(grep -o '"pool_size": [0-9]*' "configs/campaign/$stage.json" | grep -o '[0-9]*$')
    # The start's figure holds for the two sets above only (large.json adds N = 500).
    start=0
    if grep -q '"validation_sets": \[\[200, 100\], \[40, 300\]\]' "configs/campaign/$stage.json"; then start=85731; fi
    awk -F, -v stage="$stage" -v pool="$pool" -v start="$start" 'NR > 1 { t += $2; vs = start > 0 ? sprintf("%+.1f %%", 100 * ($10 / start - 1)) : "—"
      printf "| %s | %d | %d | %.2f | %.3f | %.0f | %s | %.2f |\n", stage, $1, $1 * pool, t / 3600, $12, $10, vs, $11 }' "$log"
  done
  exit 0
fi
if [[ "${1:-}" == "sets" ]]; then
  # Set k of validation_sets is K instances of N from seed validation_seed + 100000 k (the trainer's).
  model=${2:?usage: scripts/campaign.sh sets MODEL [STAGE]}
  stage=${3:-${STAGES%% *}}
  [[ -x $AUTOWPT ]] || make build-cli
  python3 -c 'import json, sys
c = json.load(open(sys.argv[1]))
for k, (count, n) in enumerate(c["validation_sets"]): print(count, n, c["validation_seed"] + 100000 * k)' "configs/campaign/$stage.json" |
    while read -r count n seed; do
      OPENBLAS_NUM_THREADS=1 "$AUTOWPT" eval --model "$model" --n "$n" --instances "$count" --seed "$seed" --threads 1 | tail -1
    done
  exit 0
fi
if [[ "${1:-}" == "snapshot" ]]; then
  # Label pools, gzipped, when the run's copy holds more labels than the committed one.
  for labels in "$RUN"/labels*.csv; do
    [[ -f $labels ]] || continue
    packed=campaign/$(basename "$labels").gz
    if [[ ! -f $packed ]] || (( $(wc -l < "$labels") > $(gunzip -c "$packed" | wc -l) )); then
      gzip -9 -n -c "$labels" > "$packed"
    fi
    if [[ -f $labels.teacher ]]; then cp "$labels.teacher" "${packed%.gz}.teacher"; fi
  done
  for stage in $STAGES; do
    [[ -d $RUN/$stage ]] || continue
    mkdir -p campaign/$stage
    files=(log.csv config.json model.pt validation.png)
    if [[ "${2:-}" == "--checkpoint" ]]; then files+=(checkpoint.pt best.pt); fi
    for f in "${files[@]}"; do
      if [[ -f $RUN/$stage/$f ]]; then cp "$RUN/$stage/$f" campaign/$stage/; fi
    done
  done
  exit 0
fi
[[ -x $AUTOWPT ]] || make build-cli
export OPENBLAS_NUM_THREADS=1
# The labels first (at once when complete; both cores otherwise).
nice -n 10 "$AUTOWPT" train --config configs/campaign/imitation.json --out "$RUN/probe" --labels-only --label-jobs 2 >> "$RUN/labels.log" 2>&1
for stage in $STAGES; do
  # A fresh machine: the stage continues from its committed checkpoint.
  if [[ ! -f $RUN/$stage/checkpoint.pt && -f campaign/$stage/checkpoint.pt ]]; then
    mkdir -p "$RUN/$stage"; cp campaign/$stage/{checkpoint.pt,config.json,log.csv,model.pt} "$RUN/$stage/"
    if [[ -f campaign/$stage/best.pt ]]; then cp campaign/$stage/best.pt "$RUN/$stage/"; fi
  fi
  resume=()
  if [[ -f $RUN/$stage/checkpoint.pt ]]; then resume=(--resume); fi
  nohup nice -n 10 "$AUTOWPT" train --config configs/campaign/$stage.json --out "$RUN/$stage" --threads 1 "${resume[@]}" \
    >> "$RUN/$stage.log" 2>&1 &
  echo "campaign: $stage running in the background (log in $RUN/$stage.log)"
done

#!/usr/bin/env bash
# The model campaign of issue 28, continued where the last machine stopped: one command.
#   scripts/campaign.sh            labels (one thread) and imitation training (one thread), niced,
#                                  in the background; each resumes from what runs/campaign/ holds
#   scripts/campaign.sh snapshot   copy the run's log, plot and latest model into campaign/ to commit
# The labels are a prefix-stable stream (configs/campaign/imitation.json: 30 000 teacher plans,
# savings --improve-iterations 500): a stage trained on the first K labels reads the same file.
set -euo pipefail
cd "$(dirname "$0")/.."
AUTOWPT=build/src/cli/autowpt
RUN=runs/campaign
# The training stage to continue. Stage 1 (imitation-5k) was stopped after two epochs: its
# labels, replayed under forced returns, split to 11 % above the teacher at N = 100 (README).
# It restarts once a choice that does not fit implies the return, so the tour replays unchanged.
STAGE=${CAMPAIGN_STAGE:-}
mkdir -p "$RUN" campaign
# A fresh machine: the committed labels and checkpoint come back first.
if [[ ! -f $RUN/labels.csv && -f campaign/labels.csv.gz ]]; then gunzip -c campaign/labels.csv.gz > "$RUN/labels.csv"; fi
if [[ -n $STAGE && ! -f $RUN/$STAGE/checkpoint.pt && -f campaign/$STAGE/checkpoint.pt ]]; then
  mkdir -p "$RUN/$STAGE"; cp campaign/$STAGE/{checkpoint.pt,config.json,log.csv} "$RUN/$STAGE/"
fi
if [[ "${1:-}" == "snapshot" ]]; then
  gzip -9 -c "$RUN/labels.csv" > campaign/labels.csv.gz
  if [[ -n $STAGE ]]; then
    mkdir -p campaign/$STAGE
    for f in log.csv config.json model.pt checkpoint.pt validation.png; do
      if [[ -f $RUN/$STAGE/$f ]]; then cp "$RUN/$STAGE/$f" campaign/$STAGE/; fi
    done
  fi
  exit 0
fi
[[ -x $AUTOWPT ]] || make build-cli
export OPENBLAS_NUM_THREADS=1
# Labels on one thread beside a training stage, on both cores alone (two background jobs at most).
jobs=1
if [[ -z $STAGE ]]; then jobs=2; fi
nohup nice -n 10 "$AUTOWPT" train --config configs/campaign/imitation.json --out "$RUN/probe" --labels-only --label-jobs "$jobs" \
  >> "$RUN/labels.log" 2>&1 &
if [[ -z $STAGE ]]; then
  echo "campaign: labels running in the background (log in $RUN/labels.log); no training stage set (CAMPAIGN_STAGE)"
  exit 0
fi
resume=()
if [[ -f $RUN/$STAGE/checkpoint.pt ]]; then resume=(--resume); fi
nohup nice -n 10 "$AUTOWPT" train --config configs/campaign/$STAGE.json --out "$RUN/$STAGE" --threads 1 "${resume[@]}" \
  >> "$RUN/$STAGE.log" 2>&1 &
echo "campaign: labels and $STAGE running in the background (logs in $RUN/)"

#!/usr/bin/env bash
# Builds the fixed evaluation set: paper-preset scenarios with documented seeds and,
# for each, a reference plan from the project's strongest classical run, savings followed by
# 30 s of local search with ruin and recreate on one core. Resumable: a scenario whose plan is
# already here is skipped. Run from the repository root after `make build`:
#
#   bench/eval-set/build.sh            # one scenario at a time
#   JOBS=2 bench/eval-set/build.sh     # two side by side (each still single-threaded)
#
# Seeds: N = 100 from 900001 (100 scenarios), N = 500 from 950001 (20), N = 1000 from 990001 (5).
# No training config uses them (training draws 64-bit seeds from its own generator; validation
# sets start at 1000), and no model, option or hyper-parameter is chosen on them.
set -euo pipefail
cd "$(dirname "$0")/../.."
AUTOWPT=${AUTOWPT:-build/src/cli/autowpt}
IMPROVE_SECONDS=${IMPROVE_SECONDS:-30}
DIR=bench/eval-set
mkdir -p "$DIR/scenarios" "$DIR/references"

one() {  # n seed
  local name="paper-n$1-s$2"
  [ -s "$DIR/references/$name.json" ] && return 0
  "$AUTOWPT" generate --preset paper --n "$1" --seed "$2" -o "$DIR/scenarios/$name.json"
  "$AUTOWPT" plan "$DIR/scenarios/$name.json" --solver savings --improve "$IMPROVE_SECONDS" --seed 1 \
    -o "$DIR/references/$name.json" 2>&1 | sed "s/^/$name: /"
  "$AUTOWPT" verify "$DIR/scenarios/$name.json" "$DIR/references/$name.json" > /dev/null
}
export -f one
export AUTOWPT IMPROVE_SECONDS DIR

{
  for k in $(seq 0 99); do echo 100 $((900001 + k)); done
  for k in $(seq 0 19); do echo 500 $((950001 + k)); done
  for k in $(seq 0 4); do echo 1000 $((990001 + k)); done
} | xargs -P "${JOBS:-1}" -n 2 bash -c 'one "$0" "$1"'

#!/usr/bin/env bash
# The quality-against-time tables, continued where the last machine stopped: one command.
#   lab/anytime.sh          two niced background jobs of one thread each:
#                               1. the test set's references (300 s runs, skipped when all are
#                                  there), then the table of the defaults before the route elimination's
#                                  route elimination (--elimination 0);
#                               2. the table of today's defaults, twice (the second pass runs
#                                  the instances whose references job 1 built meanwhile).
#                               Each table is a ledger (bench/anytime-test/runs-*.csv, written
#                               after every run): a run already there is not run again, and a
#                               table whose instances had no reference yet is completed by
#                               running it again.
#   lab/anytime.sh table    print both tables and draw their plots from the ledgers, running
#                               nothing: the instances whose runs are all there (a run that had
#                               under 90 % of a core does not count; the jobs run it again)
# About 3.2 CPU-hours a table (36 instances × 3 seeds × 108 s of budgets), 1.5 for the references.
set -euo pipefail
cd "$(dirname "$0")/.."
BENCH=build/bench/bench_anytime
OUT=bench/anytime-test
mkdir -p runs "$OUT"
# A fresh machine: the dependencies (as `make` installs them), then only this benchmark.
[[ -x $BENCH ]] || { scripts/install-deps.sh && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null && cmake --build build -j"$(nproc)" --target bench_anytime; }
export OPENBLAS_NUM_THREADS=1
defaults=("$BENCH" --set test --instances 4 --seeds 3 --runs "$OUT/runs-defaults.csv" --plot "$OUT/gap-defaults.png")
before=("$BENCH" --set test --instances 4 --seeds 3 --elimination 0 --runs "$OUT/runs-elimination-0.csv" --plot "$OUT/gap-elimination-0.png")
if [[ "${1:-}" == "table" ]]; then
  echo "## today's defaults"; "${defaults[@]}" --ledger-only
  echo "## before route elimination (--elimination 0)"; "${before[@]}" --ledger-only
  exit 0
fi
nohup nice -n 10 bash -c "$(printf '%q ' "$BENCH" --set test --instances 4 --seeds 1 --build-references 300) && \
  $(printf '%q ' "${before[@]}")" >> runs/anytime-1.log 2>&1 &
nohup nice -n 10 bash -c "$(printf '%q ' "${defaults[@]}") && $(printf '%q ' "${defaults[@]}")" >> runs/anytime-2.log 2>&1 &
echo "anytime: references and the two tables running in the background (logs in runs/anytime-1.log, runs/anytime-2.log)"

#!/usr/bin/env bash
# Data-parallel training on this machine: W processes of `autowpt train`, one LibTorch thread
# each, meeting on a free loopback port. Extra arguments go to every rank (--resume, --epochs N).
# If one rank fails, the others are stopped and its exit code is returned.
#
#   scripts/train-local.sh W CONFIG DIR [ARGS…]
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 W CONFIG DIR [train arguments…]" >&2
  exit 2
fi
world=$1 config=$2 out=$3
shift 3
cd "$(dirname "$0")/.."
bin=${AUTOWPT_BIN:-build/src/cli/autowpt}
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
# A port the kernel says is free now.
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
pids=()
for ((rank = world - 1; rank >= 0; rank--)); do
  "$bin" train --config "$config" --out "$out" --threads 1 --world-size "$world" --rank "$rank" \
    --master "127.0.0.1:$port" "$@" &
  pids+=($!)
done
status=0
for pid in "${pids[@]}"; do
  wait "$pid" || {
    code=$?
    [ "$status" -eq 0 ] && status=$code
    kill "${pids[@]}" 2> /dev/null || true
  }
done
exit "$status"

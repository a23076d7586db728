#!/usr/bin/env bash
# The CUDA path, checked on a GPU machine: builds the CLI, the neural plugin, the
# neural tests and the speed benchmarks against that machine's CUDA PyTorch (its LibTorch, found
# through `python3 -c 'import torch; print(torch.utils.cmake_prefix_path)'`) and the libraries
# of scripts/cuda-prefix.sh, then runs each check and writes its log and figures to OUT.
#
#   scripts/cuda-check.sh OUT          on the GPU machine (needs CUDA, CMake, g++, PyTorch)
#   scripts/cuda-check.sh OUT --cpu    the same against Debian's LibTorch on the CPU, so that
#                                      only CUDA-specific failures can remain for the GPU
#
# The prefix is cuda-prefix/ or, when only that is there, cuda-prefix.tar.xz (what travels).
# CHECK_TRAIN_SECONDS (default 120) bounds the training run. OUT/summary.txt lists each check
# with ok or FAILED; the exit status is the number of failed checks.
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=$(realpath -m "${1:?usage: scripts/cuda-check.sh OUT [--cpu]}")
MODE=cuda
if [[ "${2:-}" == "--cpu" ]]; then MODE=cpu; fi
ROOT=$PWD
PREFIX=$ROOT/cuda-prefix
ARCH=x86_64-linux-gnu
BUILD=$ROOT/build-$MODE-check
JOBS=$(nproc)
mkdir -p "$OUT"
SUMMARY=$OUT/summary.txt
: > "$SUMMARY"
failed=0
# Runs one check: its output in OUT/NAME.log, one line in the summary.
check() {
  local name=$1
  shift
  local start=$SECONDS
  if "$@" > "$OUT/$name.log" 2>&1; then
    echo "ok      $name ($((SECONDS - start)) s)" | tee -a "$SUMMARY"
  else
    echo "FAILED  $name ($((SECONDS - start)) s): see $name.log" | tee -a "$SUMMARY"
    failed=$((failed + 1))
  fi
}

if [[ ! -d $PREFIX && -f cuda-prefix.tar.xz ]]; then mkdir -p "$PREFIX" && tar -C "$PREFIX" -xJf cuda-prefix.tar.xz; fi
if [[ ! -d $PREFIX ]]; then echo "cuda-check: no cuda-prefix/ (run scripts/cuda-prefix.sh where Debian's archive is reachable)" >&2; exit 2; fi
LIBS=$PREFIX/usr/lib/$ARCH:$PREFIX/lib/$ARCH:$PREFIX/usr/lib/$ARCH/openblas-pthread
export LD_LIBRARY_PATH=$LIBS${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
export PKG_CONFIG_LIBDIR=$PREFIX/none  # Cairo from the prefix, by its header and library
# Fontconfig: the prefix's DejaVu font (charts' text), whatever the machine has.
cat > "$PREFIX/fonts.conf" <<EOF
<?xml version="1.0"?><!DOCTYPE fontconfig SYSTEM "fonts.dtd">
<fontconfig><dir>$PREFIX/usr/share/fonts</dir><cachedir>$OUT/.fontcache</cachedir></fontconfig>
EOF
export FONTCONFIG_FILE=$PREFIX/fonts.conf
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1

cmake_args=(-DCMAKE_BUILD_TYPE=Release -DAUTOWPT_BUILD_BENCH=ON -DAUTOWPT_BUILD_TESTS=ON
            -DAUTOWPT_BLAS_LIBRARY="$PREFIX/usr/lib/$ARCH/openblas-pthread/libblas.so.3"
            -DAUTOWPT_GLOO_INCLUDE="$PREFIX/usr/include")
if [[ $MODE == cuda ]]; then
  TORCH_PREFIX=$(python3 -c 'import torch; print(torch.utils.cmake_prefix_path)')
  {
    python3 -c 'import torch; print("torch", torch.__version__, "cuda", torch.version.cuda, "available", torch.cuda.is_available())'
    nvidia-smi || true
    nvcc --version || true
  } > "$OUT/machine.txt" 2>&1
  # PyTorch's LibTorch holds Gloo itself (headers from the prefix) and is built with NCCL.
  cmake_args+=(-DCMAKE_PREFIX_PATH="$TORCH_PREFIX;$PREFIX/usr" -DAUTOWPT_LINK_GLOO=OFF -DAUTOWPT_WITH_NCCL=ON)
  DEVICE=cuda
else
  { uname -a; nproc; } > "$OUT/machine.txt" 2>&1
  cmake_args+=(-DCMAKE_PREFIX_PATH="$PREFIX/usr")
  DEVICE=cpu
fi
AUTOWPT=$BUILD/src/cli/autowpt

check configure cmake -S . -B "$BUILD" "${cmake_args[@]}"
check build cmake --build "$BUILD" -j "$JOBS" --target autowpt autowpt_neural_plugin autowpt_neural_tests bench_atom_speed bench_training_speed
if [[ ! -x $AUTOWPT ]]; then
  echo "cuda-check: the build failed; logs in $OUT" >&2
  exit "$failed"
fi

# 1. The neural tests, those that take a device on it (OnTheDevice.*: greedy plans equal to the
#    CPU's on the evaluation set's N = 100 instances, every designer, replay, every trainer).
check neural-tests env AUTOWPT_TEST_DEVICE=$DEVICE "$BUILD/tests/autowpt_neural_tests" --gtest_brief=1

# 2. plan on examples/paper-500.json, greedy, on the CPU and on the device: both verified, the
#    same IoTDs in the same order, energies equal to round-off.
plan_on() { "$AUTOWPT" plan examples/paper-500.json --solver atom --device "$1" -o "$OUT/plan-$1.json" && "$AUTOWPT" verify examples/paper-500.json "$OUT/plan-$1.json"; }
same_plans() {
  python3 - "$OUT/plan-cpu.json" "$OUT/plan-$DEVICE.json" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
ra = [r["iotds"] for r in a["routes"]]
rb = [r["iotds"] for r in b["routes"]]
ea, eb = a["total_energy_j"], b["total_energy_j"]
print(f"cpu {ea:.6f} J, {len(ra)} UAVs; device {eb:.6f} J, {len(rb)} UAVs; same order: {ra == rb}")
sys.exit(0 if ra == rb and abs(ea - eb) <= 1e-6 * abs(ea) else 1)
EOF
}
check plan-cpu plan_on cpu
if [[ $DEVICE != cpu ]]; then check plan-$DEVICE plan_on "$DEVICE"; fi
check plans-agree same_plans

# 3. Speed: the CPU (one thread) and the device in the same run.
check atom-speed-cpu "$BUILD/bench/bench_atom_speed" --sizes 100,500 --designers atom --runs 5 --device cpu
check training-speed-cpu "$BUILD/bench/bench_training_speed" --sizes 100:64,500:100 --batches 2 --device cpu
if [[ $DEVICE != cpu ]]; then
  check atom-speed-$DEVICE "$BUILD/bench/bench_atom_speed" --sizes 100,500 --designers atom --runs 5 --device "$DEVICE"
  check training-speed-$DEVICE "$BUILD/bench/bench_training_speed" --sizes 100:64,500:100 --batches 3 --device "$DEVICE"
fi

# 4. A few minutes of training at the paper's settings (N = 500, batch 100, tenma: an epoch of
#    1 000 instances), its log.csv and model brought back in OUT/train/. The CPU half trains
#    N = 100 in epochs of one batch of 20, as fast as this machine allows.
train_briefly() {
  local seconds=${CHECK_TRAIN_SECONDS:-120} config=configs/cuda-check-train.json
  if [[ $DEVICE == cpu ]]; then
    config=$OUT/train-cpu.json
    sed -e 's/"n_min": 500/"n_min": 100/' -e 's/"n_max": 500/"n_max": 100/' -e 's/"pool_size": 1000/"pool_size": 20/' \
        -e 's/"batch_size": 100/"batch_size": 20/' -e 's/"validation_n": 500/"validation_n": 100/' configs/cuda-check-train.json > "$config"
  fi
  rm -rf "$OUT/train"
  timeout --signal=INT "$seconds" "$AUTOWPT" train --config "$config" --out "$OUT/train" --device "$DEVICE" --threads 1
  local status=$?
  [[ -f $OUT/train/log.csv && -f $OUT/train/model.pt ]] || return 1
  python3 - "$OUT/train/log.csv" "$OUT/train/config.json" <<'EOF'
import csv, json, sys
pool = json.load(open(sys.argv[2]))["pool_size"]
for r in csv.DictReader(open(sys.argv[1])):
    s = float(r["seconds"])
    print(f"epoch {r['epoch']}: {s:.1f} s, {pool / s:.1f} instances/s, validation {r['validation_energy_j']} J")
EOF
  [[ $status -eq 0 || $status -eq 124 || $status -eq 130 ]]
}
check train train_briefly
rm -f "$OUT/train/checkpoint.pt" "$OUT/train/best.pt"  # the model and the log are what comes back

echo "cuda-check: $failed failed; logs and figures in $OUT" | tee -a "$SUMMARY"
exit "$failed"

#!/usr/bin/env bash
# Installs every Debian package autowpt builds, tests and benchmarks with (docs/development.md).
# Idempotent: when everything is present it only runs dpkg-query and exits.
# --fuzz: also clang and its libFuzzer runtime (scripts/fuzz.sh, `make fuzz`).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config ccache
  libtorch-dev libopenblas0-pthread libblas-dev libgloo-dev
  nlohmann-json3-dev libcli11-dev libfmt-dev libspdlog-dev libboost-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcairo2-dev fonts-dejavu-core
  python3-dev pybind11-dev python3-numpy python3-pytest python3-torch python3-matplotlib
  python3-pip python3-setuptools python3-wheel
)
if [[ "${1:-}" == "--fuzz" ]]; then PACKAGES+=(clang libclang-rt-14-dev); fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

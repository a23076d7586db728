#!/usr/bin/env bash
# Fills a folder with what scripts/cuda-check.sh needs beyond a GPU machine that has CUDA,
# CMake, a compiler and a CUDA PyTorch but no package registry: the small libraries
# of docs/development.md (nlohmann-json, CLI11, fmt, the Boost.Math headers, Cairo and the libraries it
# loads, OpenBLAS, googletest, gloo's headers, the DejaVu font), from Debian 12's own .deb
# files: `apt-get download`, then `dpkg -x` into the folder, never into /.
#   scripts/cuda-prefix.sh [DIR]        (default cuda-prefix/ and cuda-prefix.tar.xz, which
#                                        .gitignore keeps out; the packed one travels)
# Needs network access to Debian's archive (apt-get update runs first, in a private state
# folder, as root or not). Prints the folder's size; Boost is cut to the headers autowpt uses.
set -euo pipefail
cd "$(dirname "$0")/.."
PREFIX=$(realpath -m "${1:-cuda-prefix}")
ARCH=x86_64-linux-gnu

# Headers, CMake package files and link-time libraries.
DEV_PACKAGES=(nlohmann-json3-dev libcli11-dev libfmt-dev libfmt9 libboost1.74-dev libgtest-dev
              libcairo2-dev libcairo2 libopenblas0-pthread libgfortran5 libquadmath0 libgloo-dev fonts-dejavu-core)

# The shared libraries Cairo, fmt and OpenBLAS load, found from this machine's own copies
# (the same Debian 12 packages), less the C and C++ runtimes that any target machine has.
runtime_packages() {
  local lib path
  for lib in /usr/lib/$ARCH/libcairo.so.2 /usr/lib/$ARCH/openblas-pthread/libblas.so.3; do
    for path in $(ldd "$lib" | awk '/=>/ {print $3}'); do
      path=$(readlink -f "$path")
      dpkg -S "$path" 2>/dev/null || dpkg -S "${path#/usr}" 2>/dev/null || true
    done
  done | cut -d: -f1 | sort -u | grep -vxE 'libc6|libgcc-s1|libstdc\+\+6'
}
mapfile -t RUNTIME < <(runtime_packages)

STATE=$(mktemp -d)
trap 'rm -rf "$STATE"' EXIT
mkdir -p "$STATE/lists/partial" "$STATE/cache/archives/partial" "$PREFIX"
APT=(-o Dir::State::Lists="$STATE/lists" -o Dir::Cache="$STATE/cache" -o Debug::NoLocking=1)
apt-get "${APT[@]}" update -q >/dev/null
debs="$PREFIX/.debs"
mkdir -p "$debs"
(cd "$debs" && apt-get "${APT[@]}" download -q "${DEV_PACKAGES[@]}" "${RUNTIME[@]}" >/dev/null)
for deb in "$debs"/*.deb; do dpkg -x "$deb" "$PREFIX"; done
rm -rf "$debs" "$PREFIX/usr/share/doc" "$PREFIX/usr/share/man" "$PREFIX/usr/share/lintian"
# What autowpt never links: LAPACK, Cairo's static and extra libraries.
rm -f "$PREFIX/usr/lib/$ARCH/openblas-pthread/liblapack.so.3" "$PREFIX/usr/lib/$ARCH"/libcairo.a \
      "$PREFIX/usr/lib/$ARCH"/libcairo-gobject.* "$PREFIX/usr/lib/$ARCH"/libcairo-script-interpreter.*

# Boost: only the headers autowpt's sources reach (g++ -M finds them in the prefix first).
boost_users=$(grep -rl '#include <boost/' src tests bench || true)
keep=$(mktemp)
for source in $boost_users; do
  g++ -std=c++20 -M -MT x -isystem "$PREFIX/usr/include" -Isrc -Isrc/core "$source" 2>/dev/null |
    tr ' \\' '\n\n' | grep "^$PREFIX/usr/include/boost/" || true
done | sort -u > "$keep"
if [[ ! -s $keep ]]; then echo "cuda-prefix: found no Boost header that autowpt uses" >&2; exit 1; fi
find "$PREFIX/usr/include/boost" -type f | sort | comm -23 - "$keep" | xargs -r rm -f
find "$PREFIX/usr/include/boost" -type d -empty -delete
rm -f "$keep"

# Links that point through /etc/alternatives or absolute paths would leave the prefix.
find "$PREFIX" -type l | while read -r link; do
  target=$(readlink "$link")
  if [[ $target == /* ]]; then
    if [[ -e $PREFIX$target ]]; then ln -sf "$(realpath --relative-to="$(dirname "$link")" "$PREFIX$target")" "$link"; else rm -f "$link"; fi
  fi
done
# What travels to the GPU machine: the folder packed (about 10 MB; the folder is about 58 MB).
tar -C "$PREFIX" -cJf "$PREFIX.tar.xz" .
echo "cuda-prefix: $PREFIX holds $(du -sh "$PREFIX" | cut -f1) (${#DEV_PACKAGES[@]} packages and ${#RUNTIME[@]} runtime libraries); $PREFIX.tar.xz $(du -sh "$PREFIX.tar.xz" | cut -f1)"

#!/usr/bin/env bash
# Installs the Debian packages the project needs (only the missing ones) and builds it.
# Idempotent and non-interactive: run it as often as you like.
#
#   tools/setup.sh                       # release build in build/
#   tools/setup.sh --sanitize build-asan # AddressSanitizer + UBSan build in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=OFF
build_dir=build
while [ $# -gt 0 ]; do
  case "$1" in
    --sanitize) sanitize=ON ;;
    -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "setup.sh: unknown option '$1'" >&2; exit 2 ;;
    *) build_dir="$1" ;;
  esac
  shift
done

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libtbb-dev libyaml-cpp-dev libspdlog-dev libeigen3-dev
  libopencv-dev opencv-data liblbfgspp-dev liblo-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libdlib-dev libdlib-data clang-14 libclang-rt-14-dev zlib1g-dev
  xvfb libx11-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Release (no debug info) keeps a cold build of both trees within CI's time on 2 cores; the
# sanitizer tree builds at -O1 (ASan's recommendation) and skips the benchmark programs.
if [ "$sanitize" = ON ]; then
  flags=(-DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" -DDDE_BUILD_BENCHMARKS=OFF)
else
  flags=(-DCMAKE_BUILD_TYPE=Release)
fi
cmake -S . -B "$build_dir" -G Ninja -DDDE_SANITIZE="$sanitize" "${flags[@]}"
cmake --build "$build_dir" -j "$(nproc)"
"$build_dir/dde" model build --out "$build_dir/face_model.ddem"  # the face model (nodes/face_model) from ICT-FaceKit and models/landmark_offsets.txt

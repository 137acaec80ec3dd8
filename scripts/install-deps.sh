#!/usr/bin/env bash
# Installs the Debian 12 packages that the build, the tests and the benchmarks need.
# Idempotent: packages already present are left alone and apt is not called at all.
# Nothing is fetched from anywhere but Debian's archive.
# Optional group argument: `install-deps.sh demo` installs only what signcom-player, signcom-dbtool
# and signcom-render-check need to build and run (`make demo`: no GoogleTest, Google Benchmark,
# Python, Xvfb or the device tools); `install-deps.sh fuzz` also installs clang 16 and its runtime
# libraries (libFuzzer, ASan, UBSan) for `make fuzz`; `install-deps.sh package` the tools of
# `make package-check` (dpkg-shlibdeps, systemd-analyze); `install-deps.sh arm64` the aarch64 cross
# compiler, qemu-user and mmdebstrap for `make cross-arm64` (the arm64 libraries go into a sysroot,
# scripts/arm64-sysroot.sh); `install-deps.sh format` only clang-format 14 (`make format-check`,
# scripts/format.sh); with no argument the build and test packages below are installed.
set -euo pipefail
group="${1:-}"

# The build of the player and the dbtool, and what they need at run time (the renderer's EGL / GLES
# and Mesa's software driver, X11 for --display x11, KMS / GBM, GPIO and the camera's JPEG).
build_packages=(
  build-essential cmake ninja-build pkg-config git
  libglm-dev libdraco-dev libtinygltf-dev libpugixml-dev libtomlplusplus-dev libxxhash-dev
  nlohmann-json3-dev libpng-dev libeigen3-dev libmeshoptimizer-dev libwebp-dev
  libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri libgbm-dev libdrm-dev libx11-dev libstb-dev
  libgpiod-dev libjpeg62-turbo-dev
)
# The tests and benchmarks (GoogleTest, Google Benchmark, the Python test venv, Xvfb for the X11
# tests, socat for the socket tests) and the device tools (v4l-utils, gpiod).
test_packages=(
  libgtest-dev libbenchmark-dev
  python3 python3-venv python3-pip
  xvfb xauth
  socat
  v4l-utils gpiod
)
# The evaluation kit's Python environment (scripts/eval-env.sh): MediaPipe's OpenCV wheel loads
# libGL.so.1 and GLib.
eval_packages=(python3 python3-venv python3-pip libgl1 libglib2.0-0)
packages=("${build_packages[@]}" "${test_packages[@]}" "${eval_packages[@]}")
case "$group" in
  "") ;;
  demo) packages=("${build_packages[@]}") ;;
  eval) packages=("${build_packages[@]}" "${eval_packages[@]}") ;;  # make eval
  fuzz) packages+=(clang-16 libclang-rt-16-dev) ;;  # clang 14 lacks what libstdc++ 12's <expected> needs
  package) packages+=(dpkg-dev systemd adduser init-system-helpers) ;;  # make package-check: shlibdeps, systemd-analyze
  arm64) packages+=(g++-aarch64-linux-gnu qemu-user mmdebstrap file) ;;  # make cross-arm64; sysroot: arm64-sysroot.sh
  format) packages=(clang-format-14 git) ;;  # make format-check: the version that lays out the tree
  *) echo "install-deps: unknown group '$group' (known: demo, eval, fuzz, package, arm64, format)" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${#missing[@]} Debian packages and what they depend on: ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
start=$SECONDS
echo "install-deps: apt-get update"
"${sudo_cmd[@]}" apt-get update -qq
echo "install-deps: apt-get install (downloads, unpacks and sets up; minutes on a bare machine) [$((SECONDS - start)) s]"
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: ${#missing[@]} packages installed in $((SECONDS - start)) s"

#!/usr/bin/env bash
# Installs the Debian 12 packages that the build, the tests and the benchmarks need.
# Idempotent: packages already present are left alone and apt is not called at all.
# Nothing is fetched from anywhere but Debian's archive.
# Optional group argument: `install-deps.sh fuzz` also installs clang 16 and its runtime libraries
# (libFuzzer, ASan, UBSan) for `make fuzz`; `install-deps.sh package` the tools of `make package-check`
# (dpkg-shlibdeps, systemd-analyze); `install-deps.sh arm64` the aarch64 cross compiler, qemu-user and
# mmdebstrap for `make cross-arm64` (the arm64 libraries go into a sysroot, scripts/arm64-sysroot.sh);
# with no argument only the packages below are installed.
set -euo pipefail
group="${1:-}"

packages=(
  build-essential cmake ninja-build pkg-config git
  libglm-dev libdraco-dev libtinygltf-dev libpugixml-dev libtomlplusplus-dev libxxhash-dev
  nlohmann-json3-dev libpng-dev libeigen3-dev
  libgtest-dev libbenchmark-dev
  python3 python3-venv python3-pip
  libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri libgbm-dev libdrm-dev libx11-dev xvfb xauth libstb-dev
  socat
  libgpiod-dev libjpeg62-turbo-dev v4l-utils gpiod
)
case "$group" in
  "") ;;
  fuzz) packages+=(clang-16 libclang-rt-16-dev) ;;  # clang 14 lacks what libstdc++ 12's <expected> needs
  package) packages+=(dpkg-dev systemd adduser init-system-helpers) ;;  # make package-check: shlibdeps, systemd-analyze
  arm64) packages+=(g++-aarch64-linux-gnu qemu-user mmdebstrap file) ;;  # make cross-arm64; sysroot: arm64-sysroot.sh
  *) echo "install-deps: unknown group '$group' (known: fuzz, package, arm64)" >&2; exit 2 ;;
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

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"

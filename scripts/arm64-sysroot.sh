#!/usr/bin/env bash
# Makes the Debian 12 arm64 sysroot that the cross-arm64 preset builds against and that qemu-user runs
# the arm64 binaries in: `scripts/arm64-sysroot.sh [DIR]` (default build/sysroot-arm64).
#
# The tree is made by mmdebstrap --variant=extract: the arm64 .debs named below and every package they
# depend on are downloaded from Debian's archive (bookworm, bookworm-updates, bookworm-security) and
# unpacked, without maintainer scripts, into DIR. The host's package set is not touched (no
# `dpkg --add-architecture`), so it works beside any amd64 -dev package, and needs no emulation.
# Afterwards absolute symlinks are made relative (they would point into the host otherwise), and
# /lib, /bin, /sbin are merged into /usr as on an installed Debian 12.
# Idempotent: a tree whose stamp matches this package list is left alone.
set -euo pipefail
self="$(cd "$(dirname "$0")" && pwd)/$(basename "$0")"
cd "$(dirname "$0")/.."
dir="${1:-build/sysroot-arm64}"

packages=(
  # The C and C++ runtime and headers (the cross compiler brings its own too; these make the tree
  # self-contained for --sysroot and for qemu -L).
  libc6-dev libstdc++-12-dev libgcc-12-dev
  # The project's libraries (scripts/install-deps.sh lists their amd64 twins).
  libglm-dev libdraco-dev libtinygltf-dev libpugixml-dev libtomlplusplus-dev libxxhash-dev
  nlohmann-json3-dev libpng-dev zlib1g-dev libeigen3-dev libstb-dev libmeshoptimizer-dev libwebp-dev
  libegl-dev libgles-dev libgbm-dev libdrm-dev libx11-dev
  libgpiod-dev libjpeg62-turbo-dev
  # Run-time only: Mesa's EGL and llvmpipe for the headless frames of the smoke test.
  libegl-mesa0 libgl1-mesa-dri
)
stamp_text="bookworm arm64 $(sha256sum "$self" | cut -c1-16): ${packages[*]}"
if [ -f "$dir/.signcom-sysroot" ] && [ "$(cat "$dir/.signcom-sysroot")" = "$stamp_text" ]; then
  echo "arm64-sysroot: $dir is up to date"
  exit 0
fi

rm -rf "$dir"
mkdir -p "$(dirname "$dir")"
include=$(IFS=,; echo "${packages[*]}")
echo "arm64-sysroot: extracting ${#packages[@]} packages and their dependencies into $dir"
# mmdebstrap wants an empty or missing target; its own apt state lives in a temporary folder.
mmdebstrap --quiet --variant=extract --architectures=arm64 --mode=root \
  --include="$include" bookworm "$dir" \
  "deb http://deb.debian.org/debian bookworm main" \
  "deb http://deb.debian.org/debian bookworm-updates main" \
  "deb http://deb.debian.org/debian-security bookworm-security main"

# Merged /usr: Debian 12's packages still ship files under /lib; the installed system has
# /lib -> usr/lib. The toolchain and qemu need one tree, so move and link.
for d in lib bin sbin; do
  if [ -d "$dir/$d" ] && [ ! -L "$dir/$d" ]; then
    mkdir -p "$dir/usr/$d"
    cp -a "$dir/$d/." "$dir/usr/$d/"
    rm -rf "${dir:?}/$d"
  fi
  if [ -d "$dir/usr/$d" ] && [ ! -e "$dir/$d" ]; then ln -s "usr/$d" "$dir/$d"; fi
done
# qemu-user looks up every absolute path in the tree first: keep the host's /dev and /tmp visible.
rm -rf "${dir:?}/dev" "${dir:?}/tmp"

# Absolute symlinks (e.g. libfoo.so -> /lib/aarch64-linux-gnu/libfoo.so.1) would resolve into the
# host's tree: point them inside the sysroot, relatively.
root=$(cd "$dir" && pwd)
while IFS= read -r -d '' link; do
  target=$(readlink "$link")
  case "$target" in
    /*) ln -sfn "$(realpath -m --relative-to="$(dirname "$link")" "$root$target")" "$link" ;;
  esac
done < <(find "$root" -type l -print0)

# CMake package files that name absolute /usr paths (draco's exported targets do) would point the
# cross build at the host's headers and libraries: make them relative to CMAKE_SYSROOT.
while IFS= read -r -d '' f; do
  sed -i -E -e 's#set\(_IMPORT_PREFIX "/usr"\)#set(_IMPORT_PREFIX "${CMAKE_SYSROOT}/usr")#' \
    -e '/IMPORTED_LOCATION|_cmake_import_check_files_for_/s#"/usr/#"${CMAKE_SYSROOT}/usr/#g' "$f"
done < <(find "$root/usr/lib" "$root/usr/share" -path '*cmake*' \( -iname '*targets*.cmake' \) -print0)

echo "$stamp_text" >"$dir/.signcom-sysroot"
echo "arm64-sysroot: $(du -sh "$dir" | cut -f1) in $dir"

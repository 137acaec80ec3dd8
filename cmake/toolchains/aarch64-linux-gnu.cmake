# Cross toolchain for aarch64 Linux (Raspberry Pi 4/5, i.MX8, Jetson class boards) with Debian 12's
# g++-aarch64-linux-gnu and an arm64 sysroot made by scripts/arm64-sysroot.sh (docs/arm64.md).
#
# The sysroot is SIGNCOM_ARM64_SYSROOT (cache or environment variable), else build/sysroot-arm64 in
# the source tree. Headers, libraries, CMake packages and pkg-config files come only from it;
# programs (pkg-config, ninja) come from the host. Test programs, when built, run under
# qemu-aarch64 through CMAKE_CROSSCOMPILING_EMULATOR.

set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# g++ contracts a * b + c into one fused multiply-add wherever the target has one (all of aarch64,
# none of the x86-64 baseline): the device would then round differently from the x86 build that the
# tests check. Off, the arithmetic is the same IEEE sequence on both.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off")

if(NOT SIGNCOM_ARM64_SYSROOT)
  if(DEFINED ENV{SIGNCOM_ARM64_SYSROOT} AND NOT "$ENV{SIGNCOM_ARM64_SYSROOT}" STREQUAL "")
    set(SIGNCOM_ARM64_SYSROOT "$ENV{SIGNCOM_ARM64_SYSROOT}")
  else()
    get_filename_component(SIGNCOM_ARM64_SYSROOT "${CMAKE_CURRENT_LIST_DIR}/../../build/sysroot-arm64" ABSOLUTE)
  endif()
endif()
if(NOT EXISTS "${SIGNCOM_ARM64_SYSROOT}/usr/include/aarch64-linux-gnu")
  message(FATAL_ERROR "aarch64 toolchain: no arm64 sysroot at ${SIGNCOM_ARM64_SYSROOT} "
                      "(expected usr/include/aarch64-linux-gnu there): run scripts/arm64-sysroot.sh")
endif()
# try_compile projects re-read this file without the cache: hand the sysroot on through the
# environment.
set(ENV{SIGNCOM_ARM64_SYSROOT} "${SIGNCOM_ARM64_SYSROOT}")

set(CMAKE_SYSROOT "${SIGNCOM_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH "${SIGNCOM_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# The host's pkg-config (pkgconf) reads only the sysroot's .pc files and prefixes their paths.
set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_LIBDIR}
    "${SIGNCOM_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${SIGNCOM_ARM64_SYSROOT}/usr/share/pkgconfig:${SIGNCOM_ARM64_SYSROOT}/usr/lib/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${SIGNCOM_ARM64_SYSROOT}")

find_program(SIGNCOM_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(SIGNCOM_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${SIGNCOM_QEMU_AARCH64};-L;${SIGNCOM_ARM64_SYSROOT}")
endif()

# Install rules and the Debian package (docs/kiosk.md "Installing"). Included last from the top
# CMakeLists.txt. `cmake --build B --target package` (make package) builds the .deb with CPack;
# scripts/package-check.sh installs and checks it (make package-check).
#
# Layout (prefix /usr for the package, CMAKE_INSTALL_PREFIX in general):
#   bin/signcom-player, bin/signcom-dbtool, bin/signcom-latency-report
#   share/signcom/default.scpk          the sample corpus packed at build time (target signcom_default_pack)
#   share/signcom/avatars/              the VALID avatars, the default one among them (default_avatar_path()
#                                       finds it from bin/..), their licence and provenance
#   share/signcom/avatar/signer.glb     the generated signer (fallback, --avatar)
#   lib/systemd/system/signcom-player.{socket,service}
#   lib/udev/rules.d/60-signcom-gpio.rules
#   share/doc/signcom-player/*.md
#   /etc/signcom/player.toml            conffile: --print-config of the defaults (test_config checks)

include(GNUInstallDirs)

set(SIGNCOM_PACKAGING_DIR ${PROJECT_SOURCE_DIR}/packaging)

install(TARGETS signcom-player signcom-dbtool signcom-latency-report RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The default pack: signcom-dbtool packs assets/corpus at build time (part of `all`). Where the build
# cross-compiles without an emulator for the target's dbtool, no pack is built or installed.
set(_signcom_pack ${PROJECT_BINARY_DIR}/share/signcom/default.scpk)
if(NOT CMAKE_CROSSCOMPILING OR CMAKE_CROSSCOMPILING_EMULATOR)
  file(GLOB _signcom_corpus_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/assets/corpus/*)
  add_custom_command(OUTPUT ${_signcom_pack}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/signcom
    COMMAND signcom-dbtool pack ${PROJECT_SOURCE_DIR}/assets/corpus/corpus.toml -o ${_signcom_pack}
    DEPENDS signcom-dbtool ${_signcom_corpus_files}
    COMMENT "Packing assets/corpus into share/signcom/default.scpk"
    VERBATIM)
  add_custom_target(signcom_default_pack ALL DEPENDS ${_signcom_pack})
  install(FILES ${_signcom_pack} DESTINATION ${CMAKE_INSTALL_DATADIR}/signcom)
else()
  message(STATUS "SignComInstall: cross build without CMAKE_CROSSCOMPILING_EMULATOR: no default pack")
endif()

install(FILES ${PROJECT_SOURCE_DIR}/assets/avatar/signer.glb DESTINATION ${CMAKE_INSTALL_DATADIR}/signcom/avatar)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/avatars/ DESTINATION ${CMAKE_INSTALL_DATADIR}/signcom/avatars)
install(FILES ${SIGNCOM_PACKAGING_DIR}/etc/signcom/player.toml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/signcom)
install(FILES ${SIGNCOM_PACKAGING_DIR}/systemd/signcom-player.socket ${SIGNCOM_PACKAGING_DIR}/systemd/signcom-player.service
        DESTINATION lib/systemd/system)
install(FILES ${SIGNCOM_PACKAGING_DIR}/udev/60-signcom-gpio.rules DESTINATION lib/udev/rules.d)
install(FILES ${PROJECT_SOURCE_DIR}/docs/kiosk.md ${PROJECT_SOURCE_DIR}/docs/player.md ${PROJECT_SOURCE_DIR}/docs/protocol.md
              ${PROJECT_SOURCE_DIR}/docs/latency.md ${SIGNCOM_PACKAGING_DIR}/debian/copyright
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/signcom-player)

# CPack: one Debian package, signcom-player.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME signcom-player)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "SignCom Player project")
set(CPACK_PACKAGE_CONTACT "SignCom Player maintainers <signcom-player@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "French Sign Language avatar player for kiosk devices")
set(CPACK_PACKAGE_DESCRIPTION
    "Data-driven signing avatar after Gibet et al., The SignCom System (ACM TiiS 2011).\n\
signcom-player plays glosses from a motion pack on a GLES display (KMS, X11 or\n\
headless), driven by a recognizer over a Unix socket (systemd socket activation,\n\
sd_notify watchdog). Includes signcom-dbtool, signcom-latency-report, the sample\n\
pack, the avatar, systemd units and /etc/signcom/player.toml.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
# Library dependencies from dpkg-shlibdeps; the scripts' tools by name; Mesa's drivers are loaded
# by libEGL at run time, so shlibdeps cannot see them.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser, init-system-helpers (>= 1.54)")
if(NOT CMAKE_CROSSCOMPILING)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  # A cross build (docs/arm64.md): dpkg-shlibdeps cannot see the target's libraries (a sysroot, not
  # dpkg's database), so the list it gives natively on Debian 12 is written out; the architecture
  # is the target's, not the build machine's.
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", libc6 (>= 2.35), libdraco7 (>= 1.5.5+dfsg), libdrm2 (>= 2.4.62), "
         "libegl1, libgbm1 (>= 8.1~0), libgcc-s1 (>= 3.4), libgles2, libgpiod2 (>= 1.5.1), libjpeg62-turbo (>= 1.3.1), "
         "libmeshoptimizer2d (>= 0.18+dfsg), "
         "libpng16-16 (>= 1.6.2-1), libpugixml1v5 (>= 1.6), libstb0, libstdc++6 (>= 11), libtomlplusplus3 (>= 3.2.0), "
         "libwebp7 (>= 1.2.4), libx11-6, libxxhash0 (>= 0.7.1)")
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  endif()
endif()
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libegl-mesa0, libgl1-mesa-dri")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "gpiod, v4l-utils")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${SIGNCOM_PACKAGING_DIR}/debian/conffiles ${SIGNCOM_PACKAGING_DIR}/debian/postinst
    ${SIGNCOM_PACKAGING_DIR}/debian/prerm ${SIGNCOM_PACKAGING_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)
include(CPack)

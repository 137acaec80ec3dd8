# signcom::platform tests: display registry, the headless clock, an X11 window under Xvfb, and the
# KMS modesetting/page-flip code against the fake DRM device (LD_PRELOAD, fake_drm.cpp).
if(NOT SIGNCOM_HAVE_GLES)
  return()
endif()
signcom_test(NAME test_platform_display SOURCES test_platform_display.cpp LIBS signcom::platform)
set_tests_properties(test_platform_display PROPERTIES ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1")

if(TARGET PkgConfig::LIBDRM AND TARGET PkgConfig::GBM)
  add_library(signcom_fake_drm SHARED fake_drm.cpp)
  target_link_libraries(signcom_fake_drm PRIVATE PkgConfig::LIBDRM ${CMAKE_DL_LIBS})
  target_compile_options(signcom_fake_drm PRIVATE -U_FORTIFY_SOURCE)
  signcom_warnings(signcom_fake_drm)
  signcom_test(NAME test_kms_fake_drm SOURCES test_kms_fake_drm.cpp LIBS signcom::platform PkgConfig::LIBDRM ${CMAKE_DL_LIBS})
  target_include_directories(test_kms_fake_drm PRIVATE ${PROJECT_SOURCE_DIR}/platform/src)
  add_dependencies(test_kms_fake_drm signcom_fake_drm)
  set_tests_properties(test_kms_fake_drm PROPERTIES ENVIRONMENT "LD_PRELOAD=$<TARGET_FILE:signcom_fake_drm>")

  # What each FlipWait costs on the fake's vblank schedule (docs/latency.md); the test runs it short.
  add_executable(kms_present_bench kms_present_bench.cpp)
  target_link_libraries(kms_present_bench PRIVATE signcom::platform PkgConfig::LIBDRM ${CMAKE_DL_LIBS})
  target_include_directories(kms_present_bench PRIVATE ${PROJECT_SOURCE_DIR}/platform/src)
  signcom_warnings(kms_present_bench)
  add_dependencies(kms_present_bench signcom_fake_drm)
  add_test(NAME kms_present_bench_smoke COMMAND kms_present_bench 12 4 1)
  set_tests_properties(kms_present_bench_smoke PROPERTIES
    ENVIRONMENT "LD_PRELOAD=$<TARGET_FILE:signcom_fake_drm>")
endif()

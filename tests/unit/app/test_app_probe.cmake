# The latency probe end to end (tests/unit/app/test_app_probe.py): signcom-player headless
# with --socket and --probe-log against the fake gpiochip (LD_PRELOAD, tests/fakes), a test-side
# photodiode driven by the marker patch as rendered (read from the --out y4m FIFO), and
# `signcom-player latency-report` on the log. Needs the renderer and libgpiod (the fake's target is
# made in tests/unit/latency).
if(NOT TARGET signcom::render OR NOT TARGET PkgConfig::LIBGPIOD)
  return()
endif()
# The fake V4L2 device (its target, too, is made in tests/unit/latency) needs libjpeg.
find_package(JPEG)
set(_probe_fake_v4l2 -)
if(JPEG_FOUND)
  set(_probe_fake_v4l2 $<TARGET_FILE:signcom_fake_v4l2>)
endif()
add_test(NAME app_probe_e2e COMMAND ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python
  ${CMAKE_CURRENT_SOURCE_DIR}/test_app_probe.py $<TARGET_FILE:signcom-dbtool> $<TARGET_FILE:signcom-player>
  ${PROJECT_SOURCE_DIR}/assets/corpus/corpus.toml ${PROJECT_SOURCE_DIR}/player/clients/python
  ${PROJECT_SOURCE_DIR}/assets/avatar/signer.glb $<TARGET_FILE:signcom_fake_gpiochip>
  ${_probe_fake_v4l2}
  ${CMAKE_CURRENT_BINARY_DIR}/app_probe_e2e 8)
set_tests_properties(app_probe_e2e PROPERTIES TIMEOUT 180)
# --self-view on the fake V4L2 device fed a quadrant pattern: the panel mirrored and upright in the
# bottom-right corner of the rendered frames (tests/unit/app/test_app_probe_selfview.py).
if(JPEG_FOUND)
  add_test(NAME app_probe_self_view COMMAND ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python
    ${CMAKE_CURRENT_SOURCE_DIR}/test_app_probe_selfview.py $<TARGET_FILE:signcom-dbtool> $<TARGET_FILE:signcom-player>
    ${PROJECT_SOURCE_DIR}/assets/corpus/corpus.toml ${PROJECT_SOURCE_DIR}/assets/avatar/signer.glb
    $<TARGET_FILE:signcom_fake_v4l2> ${CMAKE_CURRENT_BINARY_DIR}/app_probe_self_view)
  set_tests_properties(app_probe_self_view PROPERTIES TIMEOUT 120)
endif()

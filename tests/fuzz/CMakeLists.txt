# libFuzzer targets (docs/reliability.md). Added by the top CMakeLists only when the compiler is clang;
# the `fuzz` preset builds the libraries with -fsanitize=fuzzer-no-link,address,undefined and these
# targets link with -fsanitize=fuzzer (libFuzzer's main). `make fuzz` or scripts/fuzz.sh runs them.
# One target per input format; each links only the library whose parser it exercises.

add_custom_target(fuzz_targets)

# signcom_fuzz(NAME name SOURCE file LIBS ...): one libFuzzer program.
function(signcom_fuzz)
  cmake_parse_arguments(F "" "NAME;SOURCE" "LIBS" ${ARGN})
  foreach(_lib ${F_LIBS})
    if(NOT TARGET ${_lib})
      message(STATUS "fuzz: ${F_NAME} skipped (${_lib} is not built here)")
      return()
    endif()
  endforeach()
  add_executable(${F_NAME} ${F_SOURCE})
  target_link_libraries(${F_NAME} PRIVATE ${F_LIBS})
  target_compile_options(${F_NAME} PRIVATE -fsanitize=fuzzer)
  target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer)
  signcom_warnings(${F_NAME})
  add_dependencies(fuzz_targets ${F_NAME})
endfunction()

signcom_fuzz(NAME fuzz_pack SOURCE fuzz_pack.cpp LIBS signcom::pack)
signcom_fuzz(NAME fuzz_fragment SOURCE fuzz_fragment.cpp LIBS signcom::pack)
signcom_fuzz(NAME fuzz_bvh SOURCE fuzz_bvh.cpp LIBS signcom::import)
signcom_fuzz(NAME fuzz_c3d SOURCE fuzz_c3d.cpp LIBS signcom::import)
signcom_fuzz(NAME fuzz_eaf SOURCE fuzz_eaf.cpp LIBS signcom::import)
signcom_fuzz(NAME fuzz_pose SOURCE fuzz_pose.cpp LIBS signcom::import)
signcom_fuzz(NAME fuzz_manifest SOURCE fuzz_manifest.cpp LIBS signcom::corpus)
signcom_fuzz(NAME fuzz_script SOURCE fuzz_script.cpp LIBS signcom::anim signcom::synth)
signcom_fuzz(NAME fuzz_gloss_index SOURCE fuzz_gloss_index.cpp LIBS signcom::index)
signcom_fuzz(NAME fuzz_face_section SOURCE fuzz_face_section.cpp LIBS signcom::face)
signcom_fuzz(NAME fuzz_ipc_message SOURCE fuzz_ipc_message.cpp LIBS signcom::ipc)
signcom_fuzz(NAME fuzz_avatar SOURCE fuzz_avatar.cpp LIBS signcom::render)

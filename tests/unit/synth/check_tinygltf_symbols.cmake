# Regression check for the tinygltf symbol clash (see player/gltf/include/signcom/gltf/tiny_gltf.h):
# libdraco.so exports its own bundled tinygltf under the names `tinygltf::...`, so a program that
# imports any `tinygltf::` symbol may have it served by draco's copy, with another struct layout.
# Usage: cmake -DNM=<nm> -DPROGRAMS=<a|b|...> -DREQUIRE_DEFINED=<program> -P check_tinygltf_symbols.cmake
# Fails when any program has an undefined (imported) `tinygltf::` symbol, or when REQUIRE_DEFINED
# does not define `signcom_tinygltf::` symbols itself (the check would then prove nothing).
if(NOT NM OR NOT PROGRAMS)
  message(FATAL_ERROR "check_tinygltf_symbols: NM and PROGRAMS must be given")
endif()
string(REPLACE "|" ";" _programs "${PROGRAMS}")
set(_failed FALSE)
foreach(_prog IN LISTS _programs)
  if(NOT EXISTS "${_prog}")
    message(FATAL_ERROR "check_tinygltf_symbols: program '${_prog}' does not exist")
  endif()
  execute_process(COMMAND "${NM}" -C --undefined-only "${_prog}"
    OUTPUT_VARIABLE _undef RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "check_tinygltf_symbols: '${NM} -C --undefined-only ${_prog}' failed (${_rc})")
  endif()
  string(REPLACE "\n" ";" _lines "${_undef}")
  set(_bad "")
  foreach(_line IN LISTS _lines)
    # `tinygltf::` not preceded by an identifier character: signcom_tinygltf:: does not match.
    if(_line MATCHES "(^|[^A-Za-z0-9_])tinygltf::")
      list(APPEND _bad "${_line}")
    endif()
  endforeach()
  list(LENGTH _bad _n)
  if(_n GREATER 0)
    list(JOIN _bad "\n" _shown)
    message(SEND_ERROR "${_prog} imports ${_n} tinygltf:: symbol(s), expected none (they could bind "
                       "to libdraco's bundled tinygltf; link signcom::gltf and include "
                       "<signcom/gltf/tiny_gltf.h> instead of <tiny_gltf.h>):\n${_shown}")
    set(_failed TRUE)
  else()
    message(STATUS "${_prog}: no tinygltf:: symbol imported")
  endif()
endforeach()
if(REQUIRE_DEFINED)
  execute_process(COMMAND "${NM}" -C --defined-only "${REQUIRE_DEFINED}" OUTPUT_VARIABLE _def)
  if(NOT _def MATCHES "signcom_tinygltf::TinyGLTF::")
    message(SEND_ERROR "${REQUIRE_DEFINED} defines no signcom_tinygltf::TinyGLTF:: symbol, expected "
                       "the private tinygltf of signcom::gltf to be linked in")
    set(_failed TRUE)
  endif()
endif()
if(_failed)
  message(FATAL_ERROR "check_tinygltf_symbols: failed")
endif()

# Helpers that give every library the same layout and warnings:
#   <dir>/include/signcom/<name>/*.h   public headers
#   <dir>/src/*.cpp                    private code
# signcom_library(NAME name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# defines target signcom_<name> and alias signcom::<name>.

# -Wnull-dereference and -Wrestrict are left out: with g++ 12 at -O2 they fire inside libstdc++'s own
# std::string and std::vector code (GCC bugs 105329, 105651 and relatives), not on ours.
function(signcom_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough -Wno-restrict)
  if(SIGNCOM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

function(signcom_library)
  cmake_parse_arguments(L "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target signcom_${L_NAME})
  add_library(${target} STATIC ${L_SOURCES})
  add_library(signcom::${L_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${L_PUBLIC_DEPS} PRIVATE ${L_PRIVATE_DEPS})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  signcom_warnings(${target})
endfunction()

# signcom_test(NAME name SOURCES ... LIBS ...): a GoogleTest program registered with CTest.
# Tests run from the source tree's tests/data through SIGNCOM_TEST_DATA.
function(signcom_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${T_NAME} PRIVATE
    SIGNCOM_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    SIGNCOM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SIGNCOM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  signcom_warnings(${T_NAME})
  # Tests that count allocations replace operator new/delete next to their callers; g++ 12 then
  # pairs the malloc inside with the replaced delete and warns, wrongly (the pair is consistent).
  target_compile_options(${T_NAME} PRIVATE -Wno-mismatched-new-delete)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()

# Compiler flags shared by every sepsim target, through the interface target sepsim_options.
add_library(sepsim_options INTERFACE)
target_compile_options(sepsim_options INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(SEPSIM_ARCH STREQUAL "avx2")
  target_compile_options(sepsim_options INTERFACE -mavx2 -mfma)
elseif(SEPSIM_ARCH STREQUAL "avx512")
  target_compile_options(sepsim_options INTERFACE -mavx512f -mavx512dq -mavx512vl -mfma)
elseif(SEPSIM_ARCH STREQUAL "native")
  target_compile_options(sepsim_options INTERFACE -march=native)
elseif(NOT SEPSIM_ARCH STREQUAL "portable")
  message(FATAL_ERROR "SEPSIM_ARCH must be portable, avx2, avx512 or native (got '${SEPSIM_ARCH}')")
endif()
if(SEPSIM_JET4)
  target_compile_definitions(sepsim_options INTERFACE SEPSIM_WITH_JET4)
endif()
if(SEPSIM_SANITIZE)
  # The sanitizer build finds faults; it is not timed. The compiler chooses every inlining
  # (sim/core/scalar.h), which keeps the instrumented Jet code small enough to compile fast.
  target_compile_definitions(sepsim_options INTERFACE SEPSIM_NO_FORCED_INLINING)
  target_compile_options(sepsim_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(sepsim_options INTERFACE -fsanitize=address,undefined)
endif()

if(SEPSIM_FUZZ_LIBFUZZER)
  # Coverage for libFuzzer's guidance in every library; the fuzz binaries link libFuzzer.
  target_compile_options(sepsim_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer)
  target_link_options(sepsim_options INTERFACE -fsanitize=address,undefined)
endif()

# Precompiled headers: the standard library, Eigen and ceres::Jet (every translation unit
# parses them, about a second each), and GoogleTest for the tests, compiled once for the libraries
# and once for the test programs, which reuse the first one's (the CLI, compiled as a
# position-independent executable, could not use the libraries'). With ccache, set its
# sloppiness to pch_defines,time_macros (README, "Building by hand") or it compiles them uncached.
option(SEPSIM_PCH "Precompiled headers (standard library, Eigen, ceres::Jet; GoogleTest in tests)" ON)
function(sepsim_precompile target kind)
  if(NOT SEPSIM_PCH)
    return()
  endif()
  get_property(first GLOBAL PROPERTY SEPSIM_PCH_${kind})
  if(first)
    target_precompile_headers(${target} REUSE_FROM ${first})
    return()
  endif()
  set(headers <algorithm> <array> <cmath> <cstdio> <cstdlib> <filesystem> <fstream> <functional>
      <limits> <map> <memory> <optional> <set> <sstream> <stdexcept> <string> <utility> <vector>
      <Eigen/Core> <Eigen/Geometry> <ceres/jet.h>)
  if(kind STREQUAL "test")
    list(APPEND headers <gtest/gtest.h>)
  endif()
  target_precompile_headers(${target} PRIVATE ${headers})
  set_property(GLOBAL PROPERTY SEPSIM_PCH_${kind} ${target})
endfunction()

# sepsim_add_test(NAME SOURCES... LIBS ... [NO_PCH]): one GoogleTest executable, registered
# with CTest. NO_PCH: a program without the libraries' compile definitions (Ceres', glog's),
# which the tests' precompiled header was made with and so cannot use.
function(sepsim_add_test name)
  cmake_parse_arguments(ARG "NO_PCH" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main sepsim_options)
  target_compile_definitions(${name} PRIVATE
      SEPSIM_SHARED_DATA_DIR="${SEPSIM_SHARED_DATA_DIR}"
      SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT ARG_NO_PCH)
    sepsim_precompile(${name} test)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES ENVIRONMENT "SEPSIM_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()

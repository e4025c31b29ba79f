cmake_minimum_required(VERSION 3.25)
project(sepsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SEPSIM_BUILD_TESTS "Build the test suite" ON)
option(SEPSIM_BUILD_BENCH "Build the benchmarks" OFF)
option(SEPSIM_JET4 "Add ceres::Jet<double, 4> to the scalar list (sim/core/default_scalars.h)" OFF)
option(SEPSIM_PYTHON "Build the Python package (pybind11; python/)" OFF)
set(SEPSIM_PYTHON_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH
    "The Python interpreter the package is built for (Debian's, with numpy and pandas)")
option(SEPSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SEPSIM_FUZZ_LIBFUZZER "Build the libFuzzer binaries of tests/fuzz (clang; every library instrumented for coverage)" OFF)
# Instruction set: 'portable' (x86-64 baseline, the default), 'avx2', 'avx512' or 'native'.
set(SEPSIM_ARCH "portable" CACHE STRING "Instruction set: portable, avx2, avx512, native")
set_property(CACHE SEPSIM_ARCH PROPERTY STRINGS portable avx2 avx512 native)

include(cmake/SepsimOptions.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(glog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial)

# Where the third-party reference data live (never copied into the project).
set(SEPSIM_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Reference data folder (../shared/data beside the project)")

if(SEPSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(sim)
add_subdirectory(io)
add_subdirectory(optimize)
add_subdirectory(cli)
include(cmake/SepsimInstall.cmake)
if(SEPSIM_PYTHON)
  add_subdirectory(python)
endif()
if(SEPSIM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SEPSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

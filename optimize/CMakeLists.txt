# sepsim::optimize — calibration (Ceres), design optimization (NLopt), Monte Carlo, and the
# gradient driver that runs the simulator with Jets in ceil(P/N) passes.
# Files by concern: calibration (calibrate, calibration_*, interference_traverse), design
# (design, design_study), Monte Carlo (montecarlo_*, sample_store, mpi_rank),
# sweeps (sweep), and the shared parts (batch, gradient, dispersion, random, statistics,
# elapsed.h).
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)
file(GLOB optimize_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER optimize_sources EXCLUDE REGEX "_test\\.cc$")
if(optimize_sources)
  add_library(sepsim_optimize ${optimize_sources})
else()
  add_library(sepsim_optimize INTERFACE)
endif()
add_library(sepsim::optimize ALIAS sepsim_optimize)
# Monte Carlo draws must not change with the instruction set: no FMA contraction in the
# distribution code (optimize/random.h).
# (Its own flags: no precompiled header built with others.)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/random.cc PROPERTIES
                            COMPILE_OPTIONS -ffp-contract=off SKIP_PRECOMPILE_HEADERS ON)
if(optimize_sources)
  target_include_directories(sepsim_optimize PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_link_libraries(sepsim_optimize PUBLIC sepsim::io sepsim::sim Ceres::ceres NLopt::nlopt
                        Threads::Threads sepsim_options)
  sepsim_precompile(sepsim_optimize lib)
endif()

if(SEPSIM_BUILD_TESTS)
  file(GLOB optimize_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  if(optimize_tests)
    sepsim_add_test(optimize_test SOURCES ${optimize_tests} LIBS sepsim::optimize)
  endif()
endif()

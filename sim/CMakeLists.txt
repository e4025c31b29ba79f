# sepsim::sim — the templated simulator. Each folder is one physical concern; sources are
# collected per folder, unit tests (*_test.cc) beside them form one test program per folder.
set(SEPSIM_SIM_FOLDERS core environment aero geometry propulsion control integrators mechanics dynamics)

set(sim_sources)
foreach(folder ${SEPSIM_SIM_FOLDERS})
  file(GLOB folder_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cc)
  list(FILTER folder_sources EXCLUDE REGEX "_test\\.cc$")
  list(APPEND sim_sources ${folder_sources})
endforeach()

add_library(sepsim_sim ${sim_sources})
add_library(sepsim::sim ALIAS sepsim_sim)
target_include_directories(sepsim_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(sepsim_sim
  PUBLIC Eigen3::Eigen Ceres::ceres glog::glog sepsim_options
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared)
sepsim_precompile(sepsim_sim lib)

if(SEPSIM_BUILD_TESTS)
  foreach(folder ${SEPSIM_SIM_FOLDERS})
    file(GLOB folder_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
    if(folder_tests)
      sepsim_add_test(sim_${folder}_test SOURCES ${folder_tests} LIBS sepsim::sim)
    endif()
  endforeach()
endif()

# Jet<double, 8> arithmetic is Eigen 8-vector expressions (v = a·g.v + f.v·b) that GCC
# leaves out of line in large functions once its growth limits are reached: one call per Jet
# operation, half the time of a Jet right-hand side. In the translation units that
# instantiate the Jet equations of motion, the Jet joint solver (one per part, compiled in
# parallel) and the Jet Runge-Kutta stepper, Eigen's EIGEN_STRONG_INLINE is made
# always_inline (what it already is on MSVC), and GCC's growth limits for large functions
# and for the unit are raised from 100 % and 40 % to 400 %, so that ceres' own Jet operators
# (plain `inline`) are inlined in the large right-hand-side functions too (BENCHMARKS.md:
# instruction counts) — except in the sanitizer build, where it would only multiply the
# instrumented code (cmake/SepsimOptions.cmake).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT SEPSIM_SANITIZE)
  set(sepsim_jet_hot_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/mechanics/joint_rows_jet.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/mechanics/joint_schur_jet.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/mechanics/joint_phases_jet.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/dynamics/multibody_jet.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/integrators/explicit_rk_jet.cc)
  # Their own EIGEN_STRONG_INLINE: Eigen parsed here, not from the precompiled header.
  set_source_files_properties(${sepsim_jet_hot_sources}
    PROPERTIES COMPILE_DEFINITIONS "EIGEN_STRONG_INLINE=inline __attribute__((always_inline))"
               SKIP_PRECOMPILE_HEADERS ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set_source_files_properties(${sepsim_jet_hot_sources}
      PROPERTIES COMPILE_OPTIONS "--param=large-function-growth=400;--param=inline-unit-growth=400")
  endif()
endif()

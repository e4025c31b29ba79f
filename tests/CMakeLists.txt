# Cross-module validation and regression tests (NESC check-cases, conservation, gradients),
# and the minimal-coordinate reference models (tests/reference/) they validate against.
file(GLOB reference_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reference/*.cc)
list(FILTER reference_sources EXCLUDE REGEX "_test\\.cc$")
add_library(sepsim_reference STATIC ${reference_sources})
target_include_directories(sepsim_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sepsim_reference PUBLIC Eigen3::Eigen sepsim_options)

file(GLOB reference_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reference/*_test.cc)
if(reference_tests)
  sepsim_add_test(reference_test SOURCES ${reference_tests} LIBS sepsim_reference NO_PCH)
endif()

file(GLOB cross_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
# The scalar list's optional Jet width has its test only in the builds that instantiate it.
if(NOT SEPSIM_JET4)
  list(FILTER cross_tests EXCLUDE REGEX "scalar_list_test\\.cc$")
endif()
if(cross_tests)
  sepsim_add_test(validation_test SOURCES ${cross_tests} LIBS sepsim::optimize sepsim::io sepsim::sim sepsim_reference)
  add_dependencies(validation_test sepsim)
endif()

# The 3-D replay page in Debian's chromium (headless): about 40 s of CPU (18 s of it in
# chromium; 90-100 s of wall time measured at load average 10), so only in the release pass
# of CI, not under the sanitizers
# (the page and its test are JavaScript; sepsim only runs the three cases). Skipped
# (exit 77, with the reason) without node, chromium, the built page script or ../shared/data.
if(NOT SEPSIM_SANITIZE)
  add_test(NAME replay_browser_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_browser_test.sh $<TARGET_FILE:sepsim>)
  set_tests_properties(replay_browser_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# A Monte Carlo rank killed with SIGKILL, then the study resumed: byte-identical tables
# (the 4,000-sample NESC study run, killed and resumed: ≈ 6 s wall, 2.5 s of CPU). Process timing and mpirun, so
# only in the release pass. Skipped (exit 77) without mpirun.
if(NOT SEPSIM_SANITIZE)
  add_test(NAME mpi_kill_resume_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_kill_resume_test.sh $<TARGET_FILE:sepsim>)
  set_tests_properties(mpi_kill_resume_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# Runs and Monte Carlo studies killed with SIGKILL at seeded random moments while they write
# their outputs: every file left is whole (byte-identical to an uninterrupted run's) or
# absent (11 kills: ≈ 10 s wall on an idle machine, 2 s of CPU). Process timing, so only in the release pass.
if(NOT SEPSIM_SANITIZE)
  add_test(NAME kill_write_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_write_test.sh $<TARGET_FILE:sepsim>)
  set_tests_properties(kill_write_test PROPERTIES TIMEOUT 300)
endif()

add_subdirectory(fuzz)

# The CMake package: install into a temporary prefix, build examples/cmake_consumer against
# it and run it (one small TU; ≈ 20 s). Not in the sanitizer build (nothing to find there).
if(SEPSIM_BUILD_TESTS AND NOT SEPSIM_SANITIZE)
  add_test(NAME cmake_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake_package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
endif()

# A copy of the repository without ../shared beside it runs scripts/run_example.sh (the abort
# case to its report, with the built binary), the five paper cases and two shortened Monte
# Carlo studies (≈ 15 s of CPU, most of it the report's matplotlib). Release pass only (it
# runs the binary on files, as the other command-line tests there do).
if(NOT SEPSIM_SANITIZE)
  add_test(NAME standalone_clone_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/standalone_clone_test.sh $<TARGET_FILE:sepsim> ${PROJECT_SOURCE_DIR})
  set_tests_properties(standalone_clone_test PROPERTIES TIMEOUT 300)
endif()

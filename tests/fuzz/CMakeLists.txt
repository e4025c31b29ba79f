# Fuzz targets for every reader (fuzz_targets.h): the mutation driver sepsim_fuzz (any
# compiler; a ctest in the sanitizer build), and with SEPSIM_FUZZ_LIBFUZZER (clang) one
# libFuzzer binary per target. README "Fuzzing" has the commands.
add_library(sepsim_fuzz_targets STATIC fuzz_targets.cc)
target_include_directories(sepsim_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sepsim_fuzz_targets PUBLIC sepsim::optimize sepsim::io sepsim::sim sepsim_options)
target_compile_definitions(sepsim_fuzz_targets PRIVATE SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sepsim_fuzz fuzz_driver.cc)
target_link_libraries(sepsim_fuzz PRIVATE sepsim_fuzz_targets sepsim_options)
target_compile_definitions(sepsim_fuzz PRIVATE SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

set(SEPSIM_FUZZ_TARGETS scenario set vary units table daveml montecarlo design calibration csv)
if(SEPSIM_SANITIZE)
  # The bounded run of CI: a fixed number of mutations per target (seed 1) under ASan +
  # UBSan, so a reader that starts crashing on its own seed corpus or near it is caught, and
  # every run of CI tries the same inputs (a time bound would try more on a faster machine
  # and turn a finding into a flaky test). About 2 s per target under the sanitizers on an
  # idle 2-core machine. The long run is the README's command.
  set(fuzz_runs_scenario 200)
  set(fuzz_runs_set 500)
  set(fuzz_runs_vary 20000)
  set(fuzz_runs_units 10000)
  set(fuzz_runs_table 300)
  set(fuzz_runs_daveml 5000)
  set(fuzz_runs_montecarlo 150)
  set(fuzz_runs_design 1000)
  set(fuzz_runs_calibration 200)
  set(fuzz_runs_csv 2000)
  foreach(t ${SEPSIM_FUZZ_TARGETS})
    add_test(NAME fuzz.${t}
             COMMAND sepsim_fuzz ${t} --runs ${fuzz_runs_${t}} --seed 1 --artifacts ${PROJECT_BINARY_DIR})
    set_tests_properties(fuzz.${t} PROPERTIES TIMEOUT 120
                         ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;UBSAN_OPTIONS=print_stacktrace=1")
  endforeach()
endif()

if(SEPSIM_FUZZ_LIBFUZZER)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SEPSIM_FUZZ_LIBFUZZER needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  foreach(t ${SEPSIM_FUZZ_TARGETS})
    add_executable(fuzz_${t} fuzz_libfuzzer.cc)
    target_compile_definitions(fuzz_${t} PRIVATE SEPSIM_FUZZ_TARGET="${t}")
    target_link_libraries(fuzz_${t} PRIVATE sepsim_fuzz_targets)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

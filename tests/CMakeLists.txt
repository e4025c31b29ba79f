# Cross-module validation and regression tests (NESC check-cases, conservation, gradients).
file(GLOB cross_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(cross_tests)
  sepsim_add_test(validation_test SOURCES ${cross_tests} LIBS sepsim::io sepsim::sim)
  add_dependencies(validation_test sepsim)
endif()

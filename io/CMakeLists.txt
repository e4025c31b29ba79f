# sepsim::io — scenario and study files: YAML parsing, units, validation, --set overrides,
# study specs (plain data for optimize/), outputs.
file(GLOB io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER io_sources EXCLUDE REGEX "_test\\.cc$")
add_library(sepsim_io ${io_sources})
add_library(sepsim::io ALIAS sepsim_io)
target_include_directories(sepsim_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(sepsim_io PUBLIC sepsim::sim yaml-cpp nlohmann_json::nlohmann_json sepsim_options pugixml)
sepsim_precompile(sepsim_io lib)

if(SEPSIM_BUILD_TESTS)
  file(GLOB io_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  if(io_tests)
    sepsim_add_test(io_test SOURCES ${io_tests} LIBS sepsim::io)
  endif()
endif()

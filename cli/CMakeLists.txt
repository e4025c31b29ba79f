file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(sepsim ${cli_sources})
target_link_libraries(sepsim PRIVATE sepsim::optimize sepsim::io sepsim::sim CLI11::CLI11 sepsim_options)
target_compile_definitions(sepsim PRIVATE SEPSIM_VERSION="${PROJECT_VERSION}"
                           SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # [report] finds reports/make_report.py

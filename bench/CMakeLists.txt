find_package(benchmark REQUIRED)
add_executable(free_flight_bench free_flight_bench.cc)
target_link_libraries(free_flight_bench PRIVATE sepsim::io sepsim::sim benchmark::benchmark sepsim_options)
target_compile_definitions(free_flight_bench PRIVATE SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(montecarlo_bench montecarlo_bench.cc)
target_link_libraries(montecarlo_bench PRIVATE sepsim::optimize benchmark::benchmark sepsim_options)
target_compile_definitions(montecarlo_bench PRIVATE SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

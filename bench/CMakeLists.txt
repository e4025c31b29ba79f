find_package(benchmark REQUIRED)
add_executable(free_flight_bench free_flight_bench.cc)
target_link_libraries(free_flight_bench PRIVATE sepsim::io sepsim::sim benchmark::benchmark sepsim_options)
target_compile_definitions(free_flight_bench PRIVATE SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# [design] gradient cost of a design study as a multiple of one simulation.
add_executable(design_bench design_bench.cc)
target_link_libraries(design_bench PRIVATE sepsim::optimize sepsim_options)

# [mechanics] a core with 1–5 hinged auxiliaries: run time double / Jet8, cost per RHS.
add_executable(cluster_bench cluster_bench.cc)
target_link_libraries(cluster_bench PRIVATE sepsim::sim benchmark::benchmark sepsim_options)

add_executable(montecarlo_bench montecarlo_bench.cc)
target_link_libraries(montecarlo_bench PRIVATE sepsim::optimize benchmark::benchmark sepsim_options)
target_compile_definitions(montecarlo_bench PRIVATE SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# [calibration] one Jacobian of a captive-trajectory calibration as a multiple of one simulation.
add_executable(calibrate_bench calibrate_bench.cc)
target_link_libraries(calibrate_bench PRIVATE sepsim::optimize sepsim_options)
target_compile_definitions(calibrate_bench PRIVATE SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# [aero] one DAVE-ML evaluation of the HL-20: the model as read and a body's specialised copy.
add_executable(aero_bench aero_bench.cc)
target_link_libraries(aero_bench PRIVATE sepsim::io sepsim::sim benchmark::benchmark sepsim_options)
target_compile_definitions(aero_bench PRIVATE SEPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# SPDX-License-Identifier: MIT
# bench_sensors: samples per second through the simulated MCP2221A for each chip and setting, against the
# chip's own maximum rate at those settings.
add_executable(bench_sensors sensors_bench.cpp)
target_include_directories(bench_sensors PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_sensors PRIVATE hh_sensors hh_sensors_sim hh_common benchmark::benchmark fmt::fmt)
harness_warnings(bench_sensors)

# The on-board disturbance fit over many seeds against the simulated satellite's sources (Monte Carlo; the
# figures of docs/figures.md, "On-board disturbances"): a plain program, not a timing benchmark.
add_executable(bench_disturbance_figures disturbance_figures.cpp)
target_include_directories(bench_disturbance_figures PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_disturbance_figures PRIVATE hh_calib hh_sensors_sim)
harness_warnings(bench_disturbance_figures)

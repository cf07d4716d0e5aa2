# SPDX-License-Identifier: MIT
add_executable(bench_scenarios bench_orbit.cpp)
target_include_directories(bench_scenarios PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_scenarios PRIVATE hh_scenarios PkgConfig::GEOGRAPHICLIB benchmark::benchmark_main)
harness_warnings(bench_scenarios)

# SPDX-License-Identifier: MIT
add_executable(bench_cage cage_bench.cpp)
target_include_directories(bench_cage PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_cage PRIVATE HARNESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_cage PRIVATE hh_cage hh_cage_sim benchmark::benchmark fmt::fmt)
harness_warnings(bench_cage)

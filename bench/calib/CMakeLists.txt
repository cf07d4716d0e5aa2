# SPDX-License-Identifier: MIT
# bench_calib: each model at 1e3…1e6 samples, the bare Qhull hull under the candidate options, CSV reading, and the
# joint fit of cage and sensors beside the vector and known-magnitude fits of the same dwell means.
add_executable(bench_calib
  calibrate_bench.cpp
  joint_bench.cpp
  ${PROJECT_SOURCE_DIR}/tests/calib/synthetic.cpp
  ${PROJECT_SOURCE_DIR}/tests/calib/joint_synthetic.cpp)
target_include_directories(bench_calib PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/calib)
target_link_libraries(bench_calib PRIVATE hh_calib hh_calib_io hh_common benchmark::benchmark
                                          Qhull::qhullcpp fmt::fmt)
set_source_files_properties(calibrate_bench.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
harness_warnings(bench_calib)

# The robust fit's figures over many seeds (Monte Carlo): a plain program, not a timing benchmark.
add_executable(bench_calib_robust_figures
  robust_figures.cpp
  ${PROJECT_SOURCE_DIR}/tests/calib/synthetic.cpp)
target_include_directories(bench_calib_robust_figures PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/calib)
target_link_libraries(bench_calib_robust_figures PRIVATE hh_calib)
harness_warnings(bench_calib_robust_figures)

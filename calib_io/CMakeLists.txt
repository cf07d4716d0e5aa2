# hh_calib_io: samples for the calibration from CSV files, with errors that name file, line and column.
# Apart from calib so that calib keeps depending on Eigen and Qhull only.
add_library(hh_calib_io STATIC
  csv_error.cpp
  input_bytes.cpp
  samples_csv.cpp)
target_include_directories(hh_calib_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_calib_io PUBLIC hh_calib hh_common PRIVATE FastFloat::fast_float fmt::fmt Threads::Threads)
harness_warnings(hh_calib_io)

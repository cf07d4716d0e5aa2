# SPDX-License-Identifier: MIT
# hh_calib_io: samples for the calibration from CSV files, with errors that name file, line and column; calibration
# files written (calibration_json: calibrate's JSON and the export's, the keys the reader shares), read back
# (calibrate JSON, a campaign's results.json) and exported (C header, JSON, CSV).
# Apart from calib so that calib keeps depending on Eigen and Qhull only.
add_library(hh_calib_io STATIC
  c_header.cpp
  c_text.cpp
  calibration_file.cpp
  calibration_json.cpp
  csv_error.cpp
  input_bytes.cpp
  row_selection.cpp
  run_comparison.cpp
  run_listing.cpp
  samples_csv.cpp)
target_include_directories(hh_calib_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_calib_io PUBLIC hh_calib hh_vocabulary hh_common nlohmann_json::nlohmann_json PRIVATE FastFloat::fast_float fmt::fmt Threads::Threads)
harness_warnings(hh_calib_io)

# SPDX-License-Identifier: MIT
# hh_vocabulary: the words a run is recorded in (set-point roles, step kinds, run status, verdicts,
# calibration kinds, run_meta keys), with their text forms; for every layer that names them, without SQLite.
add_library(hh_vocabulary STATIC vocabulary.cpp)
target_include_directories(hh_vocabulary PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_vocabulary PUBLIC hh_common)
harness_warnings(hh_vocabulary)

# hh_store: the run store, DIR/run.sqlite (SQLite, WAL), written one transaction per set point, and the
# simulator's truth as typed records with their one JSON form.
add_library(hh_store STATIC
  run_store.cpp
  sim_truth.cpp
  sqlite_handle.cpp)
target_include_directories(hh_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_store PUBLIC hh_vocabulary hh_common Eigen3::Eigen
                               PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json fmt::fmt)
harness_warnings(hh_store)

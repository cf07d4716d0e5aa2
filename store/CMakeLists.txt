# SPDX-License-Identifier: MIT
# hh_store: the run store, DIR/run.sqlite (SQLite, WAL), written one transaction per set point, and the
# simulator's truth as typed records with their one JSON form.
add_library(hh_store STATIC
  run_store.cpp
  sim_truth.cpp
  sqlite_handle.cpp
  vocabulary.cpp)
target_include_directories(hh_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_store PUBLIC hh_vocabulary hh_common Eigen3::Eigen
                               PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json fmt::fmt)
harness_warnings(hh_store)

# hh_store: the run store, DIR/run.sqlite (SQLite, WAL), written one transaction per set point.
add_library(hh_store STATIC
  run_store.cpp
  sqlite_handle.cpp)
target_include_directories(hh_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_store PUBLIC hh_common PRIVATE SQLite::SQLite3 fmt::fmt)
harness_warnings(hh_store)

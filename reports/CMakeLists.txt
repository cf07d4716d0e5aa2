# hh_reports: analysis and scoring of a run (calib), results.json and the self-contained report.html.
add_library(hh_reports STATIC
  analysis.cpp
  csv_export.cpp
  html_report.cpp
  results_json.cpp
  svg_plot.cpp
  write_reports.cpp)
target_include_directories(hh_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_reports PUBLIC hh_store hh_calib nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
harness_warnings(hh_reports)

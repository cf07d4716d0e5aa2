# SPDX-License-Identifier: MIT
# hh_reports: renders a RunAnalysis: results.json, the self-contained report.html, and the CSV export.
add_library(hh_reports STATIC
  csv_export.cpp
  diagnostics_json.cpp
  diagnostics_section.cpp
  events_section.cpp
  html_report.cpp
  html_tables.cpp
  identity_section.cpp
  report_ids.cpp
  results_json.cpp
  sphere_view.cpp
  svg_plot.cpp
  uncertainty_section.cpp
  verdict_banner.cpp
  write_reports.cpp)
target_include_directories(hh_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_reports PUBLIC hh_analysis nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
harness_warnings(hh_reports)

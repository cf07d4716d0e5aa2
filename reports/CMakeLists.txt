# SPDX-License-Identifier: MIT
# hh_reports: renders a RunAnalysis: results.json, the self-contained report.html, and the CSV export.
# The sphere viewer's script is reports/sphere_viewer.js, compiled in (as live/ embeds its page); its leading
# comment block (licence, what it is) stays out of the report.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sphere_viewer.js)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/sphere_viewer.js HH_SPHERE_VIEWER_JS)
string(REGEX REPLACE "^(//[^\n]*\n)+" "" HH_SPHERE_VIEWER_JS "${HH_SPHERE_VIEWER_JS}")
configure_file(sphere_viewer_script.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/sphere_viewer_script.cpp @ONLY)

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
  ${CMAKE_CURRENT_BINARY_DIR}/sphere_viewer_script.cpp
  svg_plot.cpp
  uncertainty_section.cpp
  verdict_banner.cpp
  write_reports.cpp)
target_include_directories(hh_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_reports PUBLIC hh_analysis hh_metrology nlohmann_json::nlohmann_json PRIVATE hh_calib_io fmt::fmt)
harness_warnings(hh_reports)

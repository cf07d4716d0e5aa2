# SPDX-License-Identifier: MIT
# hh_vocabulary: the words every layer shares, one enum each with its text form (to_string) and its parse: the
# calibration model, sensor kind, axis, event severity, a supply's regulation and protection, check names,
# verdicts, set-point roles, step kinds and run status. The standard library only, below every other folder
# (calib/ included: calib/ and vocabulary/ lift out together), its headers C++17 like calib's.
if(NOT COMMAND harness_warnings)
  include(GNUInstallDirs)
  include(${CMAKE_CURRENT_LIST_DIR}/../cmake/HarnessWarnings.cmake)
endif()
add_library(hh_vocabulary STATIC
  axis.cpp
  check_name.cpp
  model.cpp
  readback.cpp
  run_words.cpp
  sensor_kind.cpp
  severity.cpp
  verdict.cpp)
add_library(HelmholtzHarness::vocabulary ALIAS hh_vocabulary)
get_filename_component(hh_vocabulary_include_dir ${CMAKE_CURRENT_SOURCE_DIR} DIRECTORY)
target_include_directories(hh_vocabulary PUBLIC $<BUILD_INTERFACE:${hh_vocabulary_include_dir}>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/helmholtz-harness>)
target_compile_features(hh_vocabulary PRIVATE cxx_std_20 INTERFACE cxx_std_17)
set_target_properties(hh_vocabulary PROPERTIES EXPORT_NAME vocabulary POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
harness_warnings(hh_vocabulary)

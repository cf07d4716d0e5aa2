# SPDX-License-Identifier: MIT
# hh_calib: ellipsoid (Hu et al. 2019 diagonal, full, auto), known-magnitude and robust fits, vector fit, coverage,
# uncertainties, the joint fit of a cage and its sensors against a scalar reference and its noise model. Depends on
# Eigen and Qhull only, and on vocabulary/ (the model names, the standard library only).
# Another project may add this folder on its own (add_subdirectory(<harness>/calib)): it then finds its two
# dependencies itself, adds vocabulary/ beside it and builds with that project's flags; the target is
# HelmholtzHarness::calib either way.
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.3 CONFIG REQUIRED)
endif()
if(NOT TARGET Qhull::qhullcpp)
  find_package(Qhull CONFIG REQUIRED)
endif()
if(NOT TARGET Threads::Threads)
  find_package(Threads REQUIRED)
endif()
if(NOT COMMAND harness_warnings)
  include(GNUInstallDirs)
  include(${CMAKE_CURRENT_LIST_DIR}/../cmake/HarnessWarnings.cmake)
endif()
if(NOT TARGET hh_vocabulary)
  add_subdirectory(${CMAKE_CURRENT_LIST_DIR}/../vocabulary ${CMAKE_CURRENT_BINARY_DIR}/vocabulary)
endif()

add_library(hh_calib STATIC
  algebraic_fit.cpp
  calibrate.cpp
  chi_square.cpp
  coverage.cpp
  data_checks.cpp
  dipole_fit.cpp
  disturbance_fit.cpp
  geometric_fit.cpp
  joint_fit.cpp
  joint_model.cpp
  joint_outputs.cpp
  joint_solver.cpp
  noise_model.cpp
  numeric_format.cpp
  robust_scale.cpp
  robust_start.cpp
  robust_vector_fit.cpp
  scale_bias.cpp
  temperature_vector_fit.cpp
  uncertainty.cpp
  vector_fit.cpp)
add_library(HelmholtzHarness::calib ALIAS hh_calib)
# Headers are included as "calib/...": the folder above this one, in the build tree and after installation.
get_filename_component(hh_calib_include_dir ${CMAKE_CURRENT_SOURCE_DIR} DIRECTORY)
target_include_directories(hh_calib PUBLIC $<BUILD_INTERFACE:${hh_calib_include_dir}>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/helmholtz-harness>)
# The library uses C++20 inside; its headers are C++17, so a C++17 project can use it.
target_compile_features(hh_calib PRIVATE cxx_std_20 INTERFACE cxx_std_17)
set_target_properties(hh_calib PROPERTIES EXPORT_NAME calib POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF)
target_link_libraries(hh_calib PUBLIC hh_vocabulary Eigen3::Eigen PRIVATE Qhull::qhullcpp Threads::Threads)
harness_warnings(hh_calib)
# Debian's Qhull 2020.2 C++ headers declare constructors with template-ids, which C++20 rejects; the one file
# that includes them is compiled as C++17 (it uses nothing newer).
set_source_files_properties(coverage.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

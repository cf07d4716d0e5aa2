# hh_calib: ellipsoid (Hu et al. 2019 diagonal, full, auto), known-magnitude and robust fits, vector fit, coverage,
# uncertainties. Depends on Eigen and Qhull only.
add_library(hh_calib STATIC
  algebraic_fit.cpp
  calibrate.cpp
  chi_square.cpp
  coverage.cpp
  data_checks.cpp
  geometric_fit.cpp
  numeric_format.cpp
  robust_scale.cpp
  robust_start.cpp
  robust_vector_fit.cpp
  temperature_vector_fit.cpp
  uncertainty.cpp
  vector_fit.cpp)
target_include_directories(hh_calib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_calib PUBLIC Eigen3::Eigen PRIVATE Qhull::qhullcpp Threads::Threads)
harness_warnings(hh_calib)
# Debian's Qhull 2020.2 C++ headers declare constructors with template-ids, which C++20 rejects; the one file
# that includes them is compiled as C++17 (it uses nothing newer).
set_source_files_properties(coverage.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

# SPDX-License-Identifier: MIT
# helmholtz_harness: the Python module (pybind11, Debian's python3): calibrate, coverage and field from the
# harness's libraries, open_run over the run store (docs/python.md). In the build tree it is importable from
# build/python (PYTHONPATH); installed into <prefix>/lib/python3.X/dist-packages, on Debian's python3 path for
# both /usr and /usr/local.
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  harness_missing("pybind11 (the Python module; or configure with -DHARNESS_BUILD_PYTHON=OFF)" "pybind11-dev")
endif()

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/helmholtz_harness)
# The module links libraries only: the JSON of `harness calibrate --json` is shaped in one place,
# calib_io/calibration_json.cpp (hh_calib_io), so the module's dict and the CLI's JSON cannot differ. NO_EXTRAS: no
# link-time optimisation (its link is the slow part of the build, for nothing measurable in these calls).
pybind11_add_module(hh_python MODULE NO_EXTRAS module.cpp)
target_link_libraries(hh_python PRIVATE hh_calib hh_calib_io hh_scenarios hh_common fmt::fmt)
# A shared object: the static libraries it links are compiled position-independent (the others need not be).
set_target_properties(hh_calib hh_calib_io hh_scenarios hh_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
set_target_properties(hh_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir}
                                           CXX_VISIBILITY_PRESET hidden)
harness_warnings(hh_python)
add_custom_command(TARGET hh_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/helmholtz_harness/__init__.py
                           ${package_dir}/__init__.py)

set(HARNESS_PYTHON_INSTALL_DIR "lib/python3.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where the Python module is installed, relative to the prefix")
install(TARGETS hh_python LIBRARY DESTINATION ${HARNESS_PYTHON_INSTALL_DIR}/helmholtz_harness)
install(FILES helmholtz_harness/__init__.py DESTINATION ${HARNESS_PYTHON_INSTALL_DIR}/helmholtz_harness)

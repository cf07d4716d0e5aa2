# SPDX-License-Identifier: MIT
# Installation and packaging, tested as a user meets them (docs/install.md, docs/python.md).
set(package_dir ${CMAKE_CURRENT_SOURCE_DIR})

# cmake --install, then a project of a user's against the prefix: find_package(HelmholtzHarness CONFIG).
add_test(NAME package_install_and_find_package
         COMMAND ${package_dir}/downstream_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# The calibration library by add_subdirectory, of the repository and of calib/, by a parent without a build type.
add_test(NAME package_add_subdirectory_repository
         COMMAND ${package_dir}/subproject_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} repository "")
add_test(NAME package_add_subdirectory_calib
         COMMAND ${package_dir}/subproject_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} calib "")
# cpack -G DEB, dpkg -x, the installed program and module.
add_test(NAME package_deb COMMAND ${package_dir}/deb_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(package_install_and_find_package package_add_subdirectory_repository
                     package_add_subdirectory_calib package_deb PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)

if(HARNESS_MAN_PAGES)
  add_test(NAME package_man_pages_and_completion
           COMMAND ${Python3_EXECUTABLE} ${package_dir}/cli_docs_test.py $<TARGET_FILE:harness>
                   ${PROJECT_BINARY_DIR}/packaging/man1 ${PROJECT_BINARY_DIR}/packaging/completion/harness)
endif()

if(HARNESS_BUILD_PYTHON)
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} ${package_dir}/python_module_test.py $<TARGET_FILE:harness>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/python-test)
  # The example of docs/python.md, on a smoke run of its own.
  add_test(NAME python_docs_example
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python MPLBACKEND=Agg
                   sh -c "rm -rf \"$3\" && \"$1\" run \"$2\" --sim --out \"$3\" --quiet >/dev/null; \"$4\" \"$5\" \"$3\" \"$3/magnitude_error.png\""
                   sh $<TARGET_FILE:harness> ${PROJECT_SOURCE_DIR}/scenarios/smoke.toml
                   ${CMAKE_CURRENT_BINARY_DIR}/python-example-run ${Python3_EXECUTABLE}
                   ${PROJECT_SOURCE_DIR}/docs/examples/magnitude_error_by_direction.py)
  set_tests_properties(python_module PROPERTIES ENVIRONMENT PYTHONPATH=${PROJECT_BINARY_DIR}/python TIMEOUT 300)
endif()

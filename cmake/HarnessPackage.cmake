# SPDX-License-Identifier: MIT
# `cpack -G DEB` in the build directory: one Debian package, helmholtz-harness, of everything `cmake --install`
# puts in place (program, model, scenarios, examples, docs, udev rule, man pages, completion, headers, static
# libraries and CMake package, Python module), under /usr whatever the build's own install prefix: every install
# destination is relative, and the program finds its data relative to itself.
set(CPACK_PACKAGE_NAME helmholtz-harness)
set(CPACK_PACKAGE_VENDOR "Helmholtz-cage validation harness contributors")
set(CPACK_PACKAGE_CONTACT "Helmholtz-cage validation harness contributors")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Helmholtz-cage magnetometer validation harness")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Helmholtz-cage magnetometer validation harness\n"
    "Drives the three coil supplies of a Helmholtz cage over Modbus, reads RM3100 and MMC5983MA\n"
    "magnetometers through an MCP2221A USB-to-I2C bridge, fits their calibrations with uncertainties,\n"
    "scores them on hold-out set points and writes a validation report; the same campaigns run against\n"
    "a simulated cage that speaks the real protocols. Includes the calibration library (headers, static\n"
    "libraries, CMake package HelmholtzHarness) and the Python module helmholtz_harness.")
# The shared libraries the program and the Python module load: dpkg-shlibdeps names their Debian packages.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The Python module runs under Debian's python3 (its ABI tag is the build's) and returns numpy arrays and
# pandas frames; the static libraries' users need the headers of what they link.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-numpy, python3-pandas")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "python3-matplotlib, libeigen3-dev, libqhull-dev, libgeographiclib-dev, libmodbus-dev, libhidapi-dev")
include(CPack)

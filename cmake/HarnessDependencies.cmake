# SPDX-License-Identifier: MIT
# All libraries come from Debian packages. A missing one stops configuration naming the package to install
# (scripts/deps.sh installs them: `main` what the harness needs, `test` what the options below add). With
# HARNESS_BUILD_TESTS, HARNESS_BUILD_BENCH, HARNESS_BUILD_PYTHON and HARNESS_MAN_PAGES off (as
# scripts/main-job.sh configures a fresh tree), nothing of the test group is looked for.
find_package(PkgConfig)

macro(harness_missing what debian_package)
  message(FATAL_ERROR "${what} not found. On Debian 12 install it with: apt-get install ${debian_package}  "
                      "(or run scripts/deps.sh, which installs every dependency)")
endmacro()

if(NOT PkgConfig_FOUND)
  harness_missing("pkg-config" "pkg-config")
endif()

find_package(Eigen3 3.3 CONFIG QUIET)
if(NOT Eigen3_FOUND)
  harness_missing("Eigen 3" "libeigen3-dev")
endif()

find_package(Qhull CONFIG QUIET) # Debian's config version is 8.0.2 (= 2020.2): ask for no version
if(NOT Qhull_FOUND OR NOT TARGET Qhull::qhullcpp)
  harness_missing("Qhull (Qhull::qhullcpp)" "libqhull-dev")
endif()

pkg_check_modules(MODBUS QUIET IMPORTED_TARGET libmodbus)
if(NOT MODBUS_FOUND)
  harness_missing("libmodbus" "libmodbus-dev")
endif()

# SHA-256 of input files (common/sha256).
pkg_check_modules(LIBCRYPTO QUIET IMPORTED_TARGET libcrypto)
if(NOT LIBCRYPTO_FOUND)
  harness_missing("OpenSSL libcrypto (SHA-256 of input files)" "libssl-dev")
endif()

# RE2: the scalar reference's pattern= runs on an instrument's lines in time linear in their length, whatever the
# pattern (std::regex backtracks: exponential time on a crafted pattern or line).
pkg_check_modules(RE2 QUIET IMPORTED_TARGET re2)
if(NOT RE2_FOUND)
  harness_missing("RE2" "libre2-dev")
endif()

pkg_check_modules(HIDAPI QUIET IMPORTED_TARGET hidapi-hidraw)
if(NOT HIDAPI_FOUND)
  harness_missing("hidapi (hidapi-hidraw)" "libhidapi-dev")
endif()

# Debian's GeographicLib 2.1.2 ships no CMake config package; its pkg-config file works.
pkg_check_modules(GEOGRAPHICLIB QUIET IMPORTED_TARGET geographiclib)
if(NOT GEOGRAPHICLIB_FOUND)
  harness_missing("GeographicLib" "libgeographiclib-dev")
endif()

# The live view's HTTP server (live/). Debian builds it as a library; the pkg-config file carries the defines
# (OpenSSL, zlib, Brotli) the header must be compiled with to match it.
pkg_check_modules(CPPHTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
if(NOT CPPHTTPLIB_FOUND)
  harness_missing("cpp-httplib" "libcpp-httplib-dev")
endif()

find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  harness_missing("CLI11" "libcli11-dev")
endif()

find_package(tomlplusplus CONFIG QUIET)
if(NOT tomlplusplus_FOUND)
  harness_missing("toml++" "libtomlplusplus-dev")
endif()

find_package(nlohmann_json 3 CONFIG QUIET)
if(NOT nlohmann_json_FOUND)
  harness_missing("nlohmann-json" "nlohmann-json3-dev")
endif()

find_package(FastFloat CONFIG QUIET)
if(NOT FastFloat_FOUND)
  harness_missing("fast_float" "libfast-float-dev")
endif()

find_package(SQLite3 QUIET)
if(NOT SQLite3_FOUND)
  harness_missing("SQLite 3" "libsqlite3-dev")
endif()

find_package(fmt CONFIG QUIET)
if(NOT fmt_FOUND)
  harness_missing("fmt" "libfmt-dev")
endif()

find_package(Threads REQUIRED)

if(HARNESS_BUILD_TESTS)
  find_package(Catch2 2 CONFIG QUIET)
  if(NOT Catch2_FOUND)
    harness_missing("Catch2 v2" "catch2")
  endif()
  include(Catch)
endif()

if(HARNESS_BUILD_BENCH)
  find_package(benchmark CONFIG QUIET)
  if(NOT benchmark_FOUND)
    message(STATUS "Google Benchmark not found (apt-get install libbenchmark-dev): bench/ is skipped")
  endif()
endif()

# Debian's python3 (with Debian's numpy and pandas), not another one earlier on PATH: the Python module is
# built for it and the tests and man-page generation run under it.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(HARNESS_BUILD_PYTHON)
  find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
  if(NOT Python3_Development.Module_FOUND)
    harness_missing("Python 3 headers (the Python module; or configure with -DHARNESS_BUILD_PYTHON=OFF)" "python3-dev")
  endif()
  set(PYBIND11_FINDPYTHON ON)
elseif(HARNESS_BUILD_TESTS OR HARNESS_MAN_PAGES)
  # The Python tests and the man-page generator run under it; the harness itself does not need it.
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(NOT Python3_Interpreter_FOUND)
    harness_missing("Python 3 (the tests and the man pages; or configure with -DHARNESS_BUILD_TESTS=OFF -DHARNESS_MAN_PAGES=OFF)" "python3")
  endif()
endif()

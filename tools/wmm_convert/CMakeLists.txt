# SPDX-License-Identifier: MIT
# wmm_convert: makes data/magnetic/NAME.wmm(.cof) (GeographicLib's format) from WMM coefficients in JSON.
add_executable(wmm_convert main.cpp)
target_link_libraries(wmm_convert PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
harness_warnings(wmm_convert)

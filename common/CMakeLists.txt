# hh_common: what every layer shares and nothing else: error kinds, clocks (real and virtual), the stop
# signal, and strict TOML reading with file:line messages.
add_library(hh_common STATIC
  clock.cpp
  stop_signal.cpp
  toml_config.cpp
  time_format.cpp)
target_include_directories(hh_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_common PUBLIC tomlplusplus::tomlplusplus PRIVATE fmt::fmt)
harness_warnings(hh_common)

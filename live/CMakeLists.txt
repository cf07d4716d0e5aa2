# SPDX-License-Identifier: MIT
# hh_live: the live campaign view of `harness run --live` (docs/live-view.md): a bounded feed the runner's
# observer publishes into, and a cpp-httplib server (Server-Sent Events) that serves it with the page.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page.html)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/page.html HH_LIVE_PAGE)
configure_file(live_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/live_page.cpp @ONLY)

add_library(hh_live STATIC
  http_front.cpp
  listen_address.cpp
  live_feed.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/live_page.cpp
  live_publisher.cpp
  live_routes.cpp
  live_server.cpp)
target_include_directories(hh_live PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_live PUBLIC hh_runner hh_calib hh_common PkgConfig::CPPHTTPLIB Threads::Threads
                              PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
harness_warnings(hh_live)

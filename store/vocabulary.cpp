// SPDX-License-Identifier: MIT
#include "store/vocabulary.hpp"

namespace hh::store::meta_key {

std::string sensor_description(std::string_view sensor) { return "sensor." + std::string(sensor) + ".description"; }
std::string sensor_settings(std::string_view sensor) { return "sensor." + std::string(sensor) + ".settings"; }
std::string sensor_bridge(std::string_view sensor) { return "sensor." + std::string(sensor) + ".bridge"; }

}  // namespace hh::store::meta_key

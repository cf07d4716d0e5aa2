// SPDX-License-Identifier: MIT
#include "sensors/sim/sim_bench.hpp"

namespace hh::sensors::sim {

SimBench::SimBench(const SensorSimConfig& config, Clock& clock, FieldSource field, Mcp2221Options bridge_options)
    : SimBench(config, clock, FieldAtPosition([&field](const Eigen::Vector3d&) { return field; }), bridge_options) {}

SimBench::SimBench(const SensorSimConfig& config, Clock& clock, const FieldAtPosition& field_at,
                   Mcp2221Options bridge_options) {
  auto device = std::make_unique<SimMcp2221>(clock, config.mcp2221);
  device_ = device.get();
  if (config.rm3100)
    rm3100_ = &static_cast<Rm3100Model&>(device->attach(
        std::make_unique<Rm3100Model>(clock, field_at(config.rm3100->imperfections.position_m), *config.rm3100)));
  if (config.mmc5983)
    mmc5983_ = &static_cast<Mmc5983Model&>(device->attach(
        std::make_unique<Mmc5983Model>(clock, field_at(config.mmc5983->imperfections.position_m), *config.mmc5983)));
  bridge_ = std::make_unique<Mcp2221Bridge>(std::move(device), clock, bridge_options);
}

std::vector<ChipTruth> SimBench::truth() const {
  std::vector<ChipTruth> out;
  if (rm3100_) out.push_back(rm3100_->truth());
  if (mmc5983_) out.push_back(mmc5983_->truth());
  return out;
}

}  // namespace hh::sensors::sim

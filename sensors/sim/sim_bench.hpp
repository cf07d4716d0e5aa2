// SPDX-License-Identifier: MIT
#pragma once
// A simulated sensor bench: one simulated MCP2221A with the RM3100 and the MMC5983MA on its bus, and the
// real Mcp2221Bridge driver over it — what the campaign runner and `harness sensors ... --sim` use.
#include <functional>
#include <memory>
#include <vector>

#include "sensors/mcp2221_bridge.hpp"
#include "sensors/sim/sim_config.hpp"

namespace hh::sensors::sim {

class SimBench {
 public:
  // `field` is the true field in the cage frame; the chips see it through their mounting and physics.
  SimBench(const SensorSimConfig& config, Clock& clock, FieldSource field, Mcp2221Options bridge_options = {});
  // Each chip senses the field at its own position (ChipImperfections::position_m): `field_at` gives the
  // field source for a position.
  using FieldAtPosition = std::function<FieldSource(const Eigen::Vector3d& position_m)>;
  SimBench(const SensorSimConfig& config, Clock& clock, const FieldAtPosition& field_at,
           Mcp2221Options bridge_options = {});

  [[nodiscard]] Mcp2221Bridge& bus() { return *bridge_; }
  [[nodiscard]] SimMcp2221& device() { return *device_; }
  [[nodiscard]] Rm3100Model* rm3100() { return rm3100_; }     // nullptr if not present
  [[nodiscard]] Mmc5983Model* mmc5983() { return mmc5983_; }  // nullptr if not present
  // The true parameters of every chip on the bus, for ground-truth scoring.
  [[nodiscard]] std::vector<ChipTruth> truth() const;

 private:
  SimMcp2221* device_ = nullptr;
  Rm3100Model* rm3100_ = nullptr;
  Mmc5983Model* mmc5983_ = nullptr;
  std::unique_ptr<Mcp2221Bridge> bridge_;
};

}  // namespace hh::sensors::sim

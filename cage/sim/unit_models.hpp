// SPDX-License-Identifier: MIT
#pragma once
// The register maps of the simulated devices, as libmodbus mappings served with modbus_reply: a supply per
// SupplyProfile (Riden RD60xx, Hanmatek HM310P, generic) and a Waveshare-style relay board. Before each reply
// the measured registers are refreshed from the physics (with read-back noise and quantisation); after a write
// the written registers drive the physics, and registers the real device does not let you write are restored.
#include <cstdint>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include "cage/sim/cage_physics.hpp"
#include "cage/supply_profile.hpp"

typedef struct _modbus_mapping_t modbus_mapping_t;  // NOLINT(bugprone-reserved-identifier): libmodbus's

namespace hh::cage::sim {

class UnitModel {
 public:
  virtual ~UnitModel();
  [[nodiscard]] modbus_mapping_t* mapping() const { return mapping_; }
  // Called before modbus_reply. Returns a Modbus exception code to answer instead (0: reply normally).
  // `frozen`: the measured registers keep their last values.
  virtual int before(int function, int address, int count, double t_s, bool frozen) = 0;
  // Called after modbus_reply with the same request.
  virtual void after(int function, int address, int count, double t_s) = 0;
  // True once the device has "disappeared" (a Riden told to reboot into its boot loader).
  [[nodiscard]] bool vanished() const { return vanished_; }

 protected:
  modbus_mapping_t* mapping_ = nullptr;
  bool vanished_ = false;
};

class SupplyModel final : public UnitModel {
 public:
  SupplyModel(const SupplyProfile& profile, int axis, CagePhysics& physics, double readback_noise_counts,
              std::uint64_t seed, double start_s);
  int before(int function, int address, int count, double t_s, bool frozen) override;
  void after(int function, int address, int count, double t_s) override;

 private:
  [[nodiscard]] bool writable(int address) const;
  [[nodiscard]] std::uint16_t& holding(int address) const;
  [[nodiscard]] std::uint16_t& measured(int address) const;
  void refresh(double t_s);
  std::uint16_t noisy(double value, double scale, bool signed_value);

  SupplyProfile profile_;
  int axis_;
  CagePhysics& physics_;
  double noise_counts_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  int register_count_ = 0;
  std::vector<std::uint16_t> snapshot_;
  int snapshot_address_ = 0;
};

class RelayBoardModel final : public UnitModel {
 public:
  RelayBoardModel(int relay_count, CagePhysics& physics);
  int before(int function, int address, int count, double t_s, bool frozen) override;
  void after(int function, int address, int count, double t_s) override;

 private:
  int relay_count_;
  CagePhysics& physics_;
};

}  // namespace hh::cage::sim

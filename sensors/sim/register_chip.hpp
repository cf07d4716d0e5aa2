// SPDX-License-Identifier: MIT
#pragma once
// A chip with an auto-incrementing register pointer: a write sets the pointer with its first byte and
// writes the rest from there; a read returns registers from the pointer on. The chip catches up with the
// Clock (finishes conversions that are due) at the start of every transfer.
#include <cstdint>
#include <span>

#include "common/clock.hpp"
#include "sensors/sim/faults.hpp"
#include "sensors/sim/i2c_target.hpp"

namespace hh::sensors::sim {

class RegisterChip : public I2cTarget {
 public:
  RegisterChip(std::uint8_t address, const Clock& clock) : address_(address), clock_(clock) {}

  [[nodiscard]] std::uint8_t address() const override { return address_; }
  bool acknowledge_address() override;
  void receive(std::span<const std::uint8_t> data) override;
  void transmit(std::span<std::uint8_t> out) override;
  [[nodiscard]] bool holds_sda_low() const override { return fault_.active(ChipFault::bus_stuck, clock_.now_s()); }

  void set_fault(ChipFault fault, double from_s) { fault_ = {fault, from_s}; }
  [[nodiscard]] const FaultPlan& fault() const { return fault_; }

 protected:
  // Finish whatever is due at now_s.
  virtual void update(double now_s) = 0;
  [[nodiscard]] virtual std::uint8_t read_register(std::uint8_t reg) = 0;
  virtual void write_register(std::uint8_t reg, std::uint8_t value) = 0;
  // After a read of `count` registers from `first` (for read-clears-flag behaviour).
  virtual void after_read(std::uint8_t first, std::size_t count) {
    (void)first;
    (void)count;
  }
  // The chip does not answer while it resets, for instance.
  [[nodiscard]] virtual bool responsive(double now_s) const {
    (void)now_s;
    return true;
  }
  [[nodiscard]] double now_s() const { return clock_.now_s(); }
  [[nodiscard]] bool fault_active(ChipFault which) const { return fault_.active(which, clock_.now_s()); }

 private:
  std::uint8_t address_;
  const Clock& clock_;
  std::uint8_t pointer_ = 0;
  FaultPlan fault_;
};

}  // namespace hh::sensors::sim

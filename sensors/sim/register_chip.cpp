// SPDX-License-Identifier: MIT
#include "sensors/sim/register_chip.hpp"

namespace hh::sensors::sim {

bool RegisterChip::acknowledge_address() {
  const double now = clock_.now_s();
  update(now);
  return responsive(now) && !fault_.active(ChipFault::nack, now);
}

void RegisterChip::receive(std::span<const std::uint8_t> data) {
  if (data.empty()) return;
  pointer_ = data[0];
  for (std::size_t i = 1; i < data.size(); ++i) write_register(pointer_++, data[i]);
}

void RegisterChip::transmit(std::span<std::uint8_t> out) {
  const std::uint8_t first = pointer_;
  for (auto& b : out) b = read_register(pointer_++);
  after_read(first, out.size());
}

}  // namespace hh::sensors::sim

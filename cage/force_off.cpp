#include "cage/force_off.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cage/modbus_bus.hpp"
#include "cage/modbus_supply.hpp"
#include "cage/ramp.hpp"
#include "cage/relay_board.hpp"

namespace hh::cage {

std::vector<ForceOffItem> force_off(const CageConfig& config, Clock& clock, EventSink sink) {
  check_slew(config);
  ModbusBusPool pool(config.bus, clock, sink);
  std::vector<ForceOffItem> items;
  const double interval = ramp_interval_s(config);
  double decay = 0;
  for (const auto& axis : config.axes) {
    ForceOffItem item{"supply " + axis.name, false, {}};
    decay = std::max(decay, axis.decay_wait_s());
    try {
      ModbusSupply supply(axis, pool.bus(axis.endpoint), clock);
      const SupplyReadback r = supply.read();
      if (r.output_on) {
        // From whatever it is set to (a bipolar supply keeps its sign), the Cage's ramp step, whole waits.
        double current = r.current_set_A;
        while (current != 0) {
          const RampStep step = ramp_step(axis.profile, config.limits.max_slew_A_per_s, interval, current, 0.0);
          clock.sleep_through_s(step.min_wait_s);
          supply.set_point(r.voltage_set_V, step.next_A);
          current = step.next_A;
        }
      }
      supply.set_output(false);
      item.ok = true;
      item.detail = r.output_on ? fmt::format("was on at {:.3f} A / {:.2f} V: ramped down, output off",
                                              r.current_out_A, r.voltage_out_V)
                                : "output off";
    } catch (const std::exception& e) {
      item.detail = e.what();
    }
    items.push_back(std::move(item));
  }
  clock.sleep_through_s(decay);
  for (const auto& board_config : config.relay_boards) {
    ForceOffItem item{"relay board " + board_config.name, false, {}};
    try {
      ModbusRelayBoard board(board_config, pool.bus(board_config.endpoint));
      std::vector<int> opened;
      for (const auto& axis : config.axes) {
        if (!axis.relays || axis.relays->board != board_config.name) continue;
        PolarityRelays relays(board, *axis.relays, axis.name);
        relays.open_all();
        opened.insert(opened.end(), {axis.relays->positive[0], axis.relays->positive[1], axis.relays->negative[0],
                                     axis.relays->negative[1]});
      }
      item.ok = true;
      item.detail = fmt::format("relays {} open (read back)", fmt::join(opened, ", "));
    } catch (const std::exception& e) {
      item.detail = e.what();
    }
    items.push_back(std::move(item));
  }
  return items;
}

}  // namespace hh::cage

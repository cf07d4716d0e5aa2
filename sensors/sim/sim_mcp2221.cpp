// SPDX-License-Identifier: MIT
#include "sensors/sim/sim_mcp2221.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "sensors/mcp2221_protocol.hpp"

namespace hh::sensors::sim {
namespace m = mcp2221;

SimMcp2221::SimMcp2221(Clock& clock, SimMcp2221Params params) : clock_(clock), params_(std::move(params)) {}

I2cTarget& SimMcp2221::attach(std::unique_ptr<I2cTarget> target) {
  if (find(target->address()))
    throw std::invalid_argument(fmt::format("two simulated I2C targets at 0x{:02X}", target->address()));
  targets_.push_back(std::move(target));
  return *targets_.back();
}

I2cTarget* SimMcp2221::find(std::uint8_t address) {
  for (auto& t : targets_)
    if (t->address() == address) return t.get();
  return nullptr;
}

bool SimMcp2221::sda_high() const {
  return std::none_of(targets_.begin(), targets_.end(), [](const auto& t) { return t->holds_sda_low(); });
}

bool SimMcp2221::unplugged() const { return params_.unplug_at_s >= 0 && clock_.now_s() >= params_.unplug_at_s; }

std::string SimMcp2221::description() const { return fmt::format("SN {} (simulated)", params_.serial_number); }

void SimMcp2221::write_report(const HidReport& report) {
  clock_.sleep_s(0.5 * params_.report_round_trip_s);
  if (unplugged()) throw HardwareError(fmt::format("MCP2221A {}: USB write failed: device unplugged", description()));
  ++reports_;
  if (report[0] == m::cmd_reset_chip && report[1] == 0xAB && report[2] == 0xCD && report[3] == 0xEF) {
    reset_engine();  // no reply: the real chip re-enumerates
    divider_ = 117;
    used_ = false;
    replies_.clear();
    return;
  }
  replies_.push_back(handle(report));
}

bool SimMcp2221::read_report(HidReport& report, double timeout_s) {
  if (unplugged()) throw HardwareError(fmt::format("MCP2221A {}: USB read failed: device unplugged", description()));
  if (replies_.empty()) {
    clock_.sleep_s(timeout_s);
    return false;
  }
  clock_.sleep_s(0.5 * params_.report_round_trip_s);
  report = replies_.front();
  replies_.pop_front();
  return true;
}

double SimMcp2221::byte_time_s() const { return 9.0 / m::speed_hz(divider_); }

bool SimMcp2221::stop_pending() const { return state_ == m::state_address_nack && clock_.now_s() < nack_stop_at_s_; }

bool SimMcp2221::busy() const { return clock_.now_s() < busy_until_s_ || stop_pending(); }

std::uint8_t SimMcp2221::visible_state() const {
  // While bytes are on the wire the engine shows a transfer state; the outcome appears once they are sent.
  if (clock_.now_s() < address_sent_at_s_) return m::state_address_wait_send;
  if (stop_pending()) return m::state_address_nack_stop_pending;
  if (busy() && (state_ == m::state_idle || state_ == m::state_write_end_no_stop || read_pending_))
    return reading_ ? m::state_read_data : m::state_write_data;
  return state_;
}

void SimMcp2221::reset_engine() {
  state_ = m::state_idle;
  nack_ = false;
  busy_until_s_ = 0;
  address_sent_at_s_ = 0;
  nack_stop_at_s_ = 0;
  write_open_ = false;
  write_buffer_.clear();
  read_buffer_.clear();
  read_offset_ = 0;
  read_pending_ = false;
}

HidReport SimMcp2221::handle(const HidReport& request) {
  switch (request[0]) {
    case m::cmd_status_set_parameters:
      return status_reply(request);
    case m::cmd_i2c_write:
    case m::cmd_i2c_write_repeated_start:
    case m::cmd_i2c_write_no_stop:
      return write_reply(request);
    case m::cmd_i2c_read:
    case m::cmd_i2c_read_repeated_start:
      return read_reply(request);
    case m::cmd_get_i2c_data:
      return get_data_reply();
    default: {
      HidReport r{};
      r[0] = request[0];
      r[1] = m::result_busy;  // commands this model does not implement (GPIO, flash, ...)
      return r;
    }
  }
}

HidReport SimMcp2221::status_reply(const HidReport& request) {
  HidReport r{};
  r[0] = m::cmd_status_set_parameters;
  r[1] = m::result_ok;
  if (request[2] == m::sub_cancel_transfer) {
    if (!used_) {
      state_ = m::state_stop_timeout;  // EasyMCP2221: a cancel before any transfer stalls the engine
      r[2] = m::cancel_marked;
    } else if (state_ != m::state_idle || write_open_ || read_pending_ || busy()) {
      reset_engine();
      r[2] = m::cancel_marked;
    } else {
      r[2] = m::cancel_already_idle;
    }
  }
  if (request[3] == m::sub_set_speed) {
    r[4] = request[4];
    if (state_ != m::state_idle || write_open_ || read_pending_ || busy()) {
      r[3] = m::speed_rejected;
    } else {
      divider_ = request[4];
      r[3] = m::speed_accepted;
    }
  }
  r[8] = visible_state();
  r[9] = static_cast<std::uint8_t>(requested_length_ & 0xFF);
  r[10] = static_cast<std::uint8_t>(requested_length_ >> 8);
  r[11] = static_cast<std::uint8_t>(transferred_length_ & 0xFF);
  r[12] = static_cast<std::uint8_t>(transferred_length_ >> 8);
  r[13] = 0;
  r[14] = divider_;
  r[15] = 0;
  r[16] = static_cast<std::uint8_t>(address_byte_ & 0xFF);
  r[17] = static_cast<std::uint8_t>(address_byte_ >> 8);
  // The NACK bit is set with the STOP that ends a NACKed transfer (assumed: shown with 0x25, not 0x24).
  r[20] = nack_ && !stop_pending() && clock_.now_s() >= address_sent_at_s_ ? 0x40 : 0x00;
  r[22] = 1;  // SCL: the model never stretches the clock forever
  r[23] = sda_high() ? 1 : 0;
  r[25] = read_pending_ ? 1 : 0;
  r[46] = 'A';
  r[47] = '6';
  r[48] = '1';
  r[49] = '2';
  return r;
}

I2cTarget* SimMcp2221::start_transfer(const HidReport& request, std::uint16_t length, bool reading) {
  used_ = true;
  nack_ = false;
  address_byte_ = request[3];
  requested_length_ = length;
  transferred_length_ = 0;
  reading_ = reading;
  if (!sda_high()) {  // SDA held low: no START can be made
    const bool repeated =
        request[0] == m::cmd_i2c_read_repeated_start || request[0] == m::cmd_i2c_write_repeated_start;
    state_ = repeated ? m::state_repeated_start_timeout : m::state_start_timeout;
    return nullptr;
  }
  I2cTarget* target = find(static_cast<std::uint8_t>(request[3] >> 1));  // accepts addr<<1 and addr<<1 | 1
  const bool slow =
      params_.slow_start_every > 0 && transfers_++ % static_cast<std::uint64_t>(params_.slow_start_every) ==
                                          static_cast<std::uint64_t>(params_.slow_start_every - 1);
  const double start_s = clock_.now_s() + (slow ? params_.slow_start_latency_s : params_.start_latency_s);
  address_sent_at_s_ = start_s + byte_time_s();  // the address byte and its ACK slot
  busy_until_s_ = address_sent_at_s_;
  if (!target || !target->acknowledge_address()) {
    state_ = m::state_address_nack;
    nack_ = true;
    nack_stop_at_s_ = address_sent_at_s_ + params_.nack_stop_pending_s;
    return nullptr;
  }
  return target;
}

HidReport SimMcp2221::write_reply(const HidReport& request) {
  HidReport r{};
  r[0] = request[0];
  const std::uint8_t command = request[0];
  const auto total = static_cast<std::uint16_t>(request[1] | (request[2] << 8));
  const auto address = static_cast<std::uint8_t>(request[3] >> 1);
  auto refuse = [&](std::uint8_t shown) {
    r[1] = m::result_busy;
    r[2] = shown;
    return r;
  };
  if (busy()) return refuse(visible_state());  // the previous chunk is still going out: send it again
  const bool continuing =
      write_open_ && command == write_command_ && address_byte_ == request[3] && total == requested_length_;
  if (!continuing) {
    if (write_open_ || read_pending_) return refuse(state_ == m::state_idle ? m::state_write_data : state_);
    const bool after_no_stop = state_ == m::state_write_end_no_stop;
    if (after_no_stop && command != m::cmd_i2c_write_repeated_start) return refuse(state_);
    if (state_ != m::state_idle && !after_no_stop) return refuse(state_);  // an error not yet cancelled
    if (total == 0) {  // the chip does nothing for a zero-length write
      r[1] = m::result_ok;
      r[2] = state_;
      return r;
    }
    if (!start_transfer(request, total, false)) {
      r[1] = m::result_ok;  // the command is taken; the failure shows in the status
      r[2] = visible_state();
      return r;
    }
    write_open_ = true;
    write_command_ = command;
    write_buffer_.clear();
    state_ = m::state_write_data;
  }
  const std::size_t chunk = std::min<std::size_t>(m::max_chunk_bytes, total - write_buffer_.size());
  write_buffer_.insert(write_buffer_.end(), request.begin() + 4,
                       request.begin() + 4 + static_cast<std::ptrdiff_t>(chunk));
  transferred_length_ = static_cast<std::uint16_t>(write_buffer_.size());
  busy_until_s_ = std::max(busy_until_s_, clock_.now_s()) + static_cast<double>(chunk) * byte_time_s();
  if (write_buffer_.size() >= total) {
    if (I2cTarget* target = find(address)) target->receive(write_buffer_);
    write_open_ = false;
    state_ = command == m::cmd_i2c_write_no_stop ? m::state_write_end_no_stop : m::state_idle;
  }
  r[1] = m::result_ok;
  r[2] = visible_state();
  return r;
}

HidReport SimMcp2221::read_reply(const HidReport& request) {
  HidReport r{};
  r[0] = request[0];
  const std::uint8_t command = request[0];
  const auto length = static_cast<std::uint16_t>(request[1] | (request[2] << 8));
  auto refuse = [&](std::uint8_t shown) {
    r[1] = m::result_busy;
    r[2] = shown;
    return r;
  };
  if (busy()) return refuse(visible_state());
  if (write_open_ || read_pending_) return refuse(state_);
  const bool after_no_stop = state_ == m::state_write_end_no_stop;
  if (after_no_stop && command != m::cmd_i2c_read_repeated_start) return refuse(state_);
  if (state_ != m::state_idle && !after_no_stop) return refuse(state_);
  if (length == 0) return refuse(state_);  // reads of zero bytes are invalid
  I2cTarget* target = start_transfer(request, length, true);
  if (!target) {
    r[1] = m::result_ok;  // taken; the failure shows when the data are asked for
    r[2] = visible_state();
    return r;
  }
  read_buffer_.assign(length, 0);
  target->transmit(read_buffer_);
  read_offset_ = 0;
  read_pending_ = true;
  transferred_length_ = length;
  busy_until_s_ += static_cast<double>(length) * byte_time_s();
  state_ = m::state_read_buffer_last;  // shown once the bytes are in
  r[1] = m::result_ok;
  r[2] = m::state_read_data;
  return r;
}

HidReport SimMcp2221::get_data_reply() {
  HidReport r{};
  r[0] = m::cmd_get_i2c_data;
  if (read_pending_ && !busy()) {
    const std::size_t n = std::min(m::max_chunk_bytes, read_buffer_.size() - read_offset_);
    std::copy_n(read_buffer_.begin() + static_cast<std::ptrdiff_t>(read_offset_), n, r.begin() + 4);
    read_offset_ += n;
    const bool last = read_offset_ >= read_buffer_.size();
    r[1] = m::result_ok;
    r[2] = last ? m::state_read_buffer_last : m::state_read_buffer_more;
    r[3] = static_cast<std::uint8_t>(n);
    if (last) {
      read_pending_ = false;
      read_buffer_.clear();
      state_ = m::state_idle;
    }
    return r;
  }
  // Still reading, or nothing to give (NACK, timeout, no read requested).
  r[1] = m::result_get_data_error;
  r[2] = visible_state();
  r[3] = read_pending_ ? 0 : m::get_data_count_error;
  return r;
}

}  // namespace hh::sensors::sim

// SPDX-License-Identifier: MIT
#include "sensors/mcp2221_bridge.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace hh::sensors {
namespace m = mcp2221;
namespace {

// Only the engine's final "address NACKed, STOP sent" is a NACK. 0x21 (address waiting to be sent) and 0x24
// (NACK seen, STOP still pending) are steps on the way, and the chip shows them while its firmware catches up:
// EasyMCP2221 polls both again and Linux hid-mcp2221 waits about 1 ms and retries (docs/hardware.md, "MCP2221A").
bool is_nack_state(std::uint8_t s) { return s == m::state_address_nack; }
bool is_timeout_state(std::uint8_t s) {
  return s == m::state_start_timeout || s == m::state_repeated_start_timeout || s == m::state_address_timeout ||
         s == m::state_write_data_timeout || s == m::state_read_data_timeout || s == m::state_stop_timeout;
}
// Transfer still on the wire: poll again.
bool is_in_flight_state(std::uint8_t s) {
  return s == 0x10 || s == 0x11 || s == 0x15 || s == 0x16 || s == 0x20 || s == m::state_address_wait_send ||
         s == 0x22 || s == m::state_address_nack_stop_pending || s == m::state_write_data ||
         s == m::state_write_data_wait_send || s == m::state_write_data_ack || s == m::state_write_data_wait_ack ||
         s == m::state_read_data || s == m::state_read_data_rcen || s == m::state_read_data_ack ||
         s == m::state_stop || s == m::state_stop_wait;
}

}  // namespace

Mcp2221Bridge::Mcp2221Bridge(std::unique_ptr<HidDevice> device, Clock& clock, Mcp2221Options options)
    : device_(std::move(device)), clock_(clock), options_(options) {
  timeout_s_ = options_.transfer_timeout_s;
  // As Linux's hid-mcp2221 does at probe (mcp_set_i2c_speed): the speed first, and a cancel only when the chip
  // refuses it (a transfer an earlier program left pending). The engine's state is not trusted before that: a
  // cancel sent to an engine that was never used stalls it until the next reset (EasyMCP2221's documentation).
  set_speed_hz(options_.i2c_speed_hz);
  const m::Status s = status();
  if (!s.scl_high || !s.sda_high) recover();  // a line held low: a cancel may free it, else it is refused
  if (!stuck_.empty()) throw I2cError(I2cError::Kind::bus_stuck, 0, stuck_);
}

std::string Mcp2221Bridge::description() const { return "MCP2221A " + device_->description(); }

HidReport Mcp2221Bridge::exchange(const HidReport& request) {
  device_->write_report(request);
  HidReport reply{};
  if (!device_->read_report(reply, options_.reply_timeout_s))
    throw I2cError(I2cError::Kind::transport, 0,
                   fmt::format("{}: no reply to command 0x{:02X} within {:.0f} ms (unplugged or reset?)",
                               description(), request[0], options_.reply_timeout_s * 1e3));
  ++reports_;
  if (reply[0] != request[0]) {
    // A reply was lost or duplicated: drain what is queued so the next command starts in step.
    HidReport stray{};
    for (int i = 0; i < 8 && device_->read_report(stray, 0.01); ++i) {
    }
    throw I2cError(I2cError::Kind::transport, 0,
                   fmt::format("{}: reply 0x{:02X} to command 0x{:02X}: report stream out of step", description(),
                               reply[0], request[0]));
  }
  return reply;
}

m::Status Mcp2221Bridge::status() { return m::decode_status(exchange(m::encode_status())); }

void Mcp2221Bridge::set_speed_hz(int scl_hz) {
  const std::uint8_t divider = m::speed_divider(scl_hz);
  HidReport reply = exchange(m::encode_status(false, divider));
  if (reply[3] != m::speed_accepted) {
    // The chip refuses a new speed while a transfer is pending: after about a millisecond (Linux waits 980 to
    // 1000 us), cancel it (a busy engine only) and ask again, as EasyMCP2221's I2C_speed does.
    clock_.sleep_s(1e-3);
    recover();
    reply = exchange(m::encode_status(false, divider));
  }
  if (reply[3] != m::speed_accepted)
    throw I2cError(I2cError::Kind::transport, 0,
                   fmt::format("{}: I2C speed {} kHz rejected (reply 0x{:02X}, engine {})", description(),
                               scl_hz / 1000, reply[3], m::engine_state_name(reply[8])));
  divider_ = divider;
}

void Mcp2221Bridge::ensure_usable() {
  if (stuck_.empty()) return;
  // The bus may have been freed (sensor board power-cycled) since: look again before refusing.
  const m::Status s = status();
  if (s.scl_high && s.sda_high && s.engine_state == m::state_idle) {
    stuck_.clear();
    return;
  }
  throw I2cError(I2cError::Kind::bus_stuck, 0, stuck_);
}

void Mcp2221Bridge::recover() {
  // Cancel only a busy engine: a cancel on an engine never used stalls it in STOP timeout (EasyMCP2221).
  m::Status s = status();
  for (int attempt = 0; attempt < 3 && s.engine_state != m::state_idle; ++attempt) {
    (void)exchange(m::encode_status(true));
    clock_.sleep_s(1e-3);
    s = status();
  }
  if (!s.sda_high || !s.scl_high) {
    stuck_ = fmt::format(
        "{}: I2C bus stuck: {} held low{} — a target is holding the line mid-byte or a pull-up is missing; "
        "power-cycle the sensor board (and replug the bridge) before trying again",
        description(), !s.sda_high && !s.scl_high ? "SCL and SDA" : (!s.sda_high ? "SDA" : "SCL"),
        s.engine_state != m::state_idle ? fmt::format(", engine {}", m::engine_state_name(s.engine_state)) : "");
  } else if (s.engine_state != m::state_idle) {
    stuck_ = fmt::format("{}: I2C engine did not return to idle after 3 cancels ({}); replug the bridge",
                         description(), m::engine_state_name(s.engine_state));
  }
}

void Mcp2221Bridge::fail(I2cError::Kind kind, std::uint8_t address, const std::string& message) {
  try {
    recover();
  } catch (const HardwareError&) {
    // The original failure is the one to report.
  }
  if (!stuck_.empty()) throw I2cError(I2cError::Kind::bus_stuck, address, stuck_);
  throw I2cError(kind, address, message);
}

void Mcp2221Bridge::fail_state(std::uint8_t address, std::uint8_t state, const char* during) {
  if (is_nack_state(state))
    fail(I2cError::Kind::nack, address,
         fmt::format("{}: no ACK from I2C address {} during {} (not connected, wrong address, or powered off)",
                     description(), format_address(address), during));
  if (is_timeout_state(state))
    fail(I2cError::Kind::timeout, address,
         fmt::format("{}: I2C {} to {} timed out in the bridge (engine {})", description(), during,
                     format_address(address), m::engine_state_name(state)));
  fail(I2cError::Kind::transport, address,
       fmt::format("{}: I2C {} to {} failed: unexpected engine state {}", description(), during,
                   format_address(address), m::engine_state_name(state)));
}

double Mcp2221Bridge::submit(const HidReport& request, std::uint8_t address, const char* what) {
  double deadline_s = -1;  // from the first refusal's reply: the engine was busy then
  for (;;) {
    const double sent_s = clock_.now_s();
    const HidReport reply = exchange(request);
    if (reply[1] == m::result_ok) return clock_.now_s();
    if (!is_in_flight_state(reply[2])) fail_state(address, reply[2], what);
    if (deadline_s < 0)
      deadline_s = clock_.now_s() + timeout_s_;
    else if (sent_s > deadline_s)
      fail(I2cError::Kind::timeout, address,
           fmt::format("{}: I2C {} at {} not accepted within {:.0f} ms (engine {})", description(), what,
                       format_address(address), timeout_s_ * 1e3, m::engine_state_name(reply[2])));
    clock_.sleep_s(options_.poll_interval_s);
  }
}

double Mcp2221Bridge::send_write(std::uint8_t command, std::uint8_t address, std::span<const std::uint8_t> data) {
  if (data.empty()) throw std::invalid_argument("I2C write of zero bytes");
  if (data.size() > m::max_transfer_bytes) throw std::invalid_argument("I2C write longer than 65535 bytes");
  const auto total = static_cast<std::uint16_t>(data.size());
  double accepted_s = clock_.now_s();
  for (std::size_t offset = 0; offset < data.size(); offset += m::max_chunk_bytes) {
    const auto chunk = data.subspan(offset, std::min(m::max_chunk_bytes, data.size() - offset));
    // Busy means the previous chunk is still going out and this one was ignored: it is sent again.
    accepted_s = submit(m::encode_i2c_write(command, address, total, chunk), address, "write");
  }
  return accepted_s;
}

void Mcp2221Bridge::wait_engine(std::uint8_t address, std::uint8_t wanted_state, double since_s) {
  // A write reply only says the data was taken; the ACKs are seen in the status (byte 20 bit 6, byte 8).
  const double deadline_s = since_s + timeout_s_;
  for (;;) {
    const double sent_s = clock_.now_s();
    const m::Status s = status();
    if (s.nack || is_nack_state(s.engine_state)) fail_state(address, m::state_address_nack, "write");
    if (s.engine_state == wanted_state) return;
    if (!is_in_flight_state(s.engine_state)) fail_state(address, s.engine_state, "write");
    if (sent_s > deadline_s)
      fail(I2cError::Kind::timeout, address,
           fmt::format("{}: I2C write to {} did not complete within {:.0f} ms (engine {})", description(),
                       format_address(address), timeout_s_ * 1e3, m::engine_state_name(s.engine_state)));
    clock_.sleep_s(options_.poll_interval_s);
  }
}

void Mcp2221Bridge::receive(std::uint8_t command, std::uint8_t address, std::span<std::uint8_t> out) {
  if (out.empty()) throw std::invalid_argument("I2C read of zero bytes");
  if (out.size() > m::max_transfer_bytes) throw std::invalid_argument("I2C read longer than 65535 bytes");
  const auto length = static_cast<std::uint16_t>(out.size());
  const double deadline_s = submit(m::encode_i2c_read(command, address, length), address, "read") + timeout_s_;
  // The chip reads into its buffer; collect it 60 bytes at a time.
  std::size_t collected = 0;
  for (;;) {
    const double sent_s = clock_.now_s();
    const HidReport reply = exchange(m::encode_get_i2c_data());
    const m::DataChunk chunk = m::decode_get_i2c_data(reply);
    const std::uint8_t s = chunk.engine_state;
    if (s == m::state_read_buffer_more || s == m::state_read_buffer_last) {
      if (chunk.count == m::get_data_count_error || collected + chunk.data.size() > out.size())
        fail(I2cError::Kind::transport, address,
             fmt::format("{}: bad data chunk from {} ({} bytes announced, {} of {} collected)", description(),
                         format_address(address), chunk.count, collected, out.size()));
      std::copy(chunk.data.begin(), chunk.data.end(), out.begin() + static_cast<std::ptrdiff_t>(collected));
      collected += chunk.data.size();
      if (s == m::state_read_buffer_last) break;
      continue;
    }
    if (!is_in_flight_state(s)) fail_state(address, s, "read");
    if (sent_s > deadline_s)
      fail(I2cError::Kind::timeout, address,
           fmt::format("{}: I2C read from {} gave {} of {} bytes within {:.0f} ms (engine {})", description(),
                       format_address(address), collected, out.size(), timeout_s_ * 1e3, m::engine_state_name(s)));
    clock_.sleep_s(options_.poll_interval_s);
  }
  if (collected != out.size())
    fail(I2cError::Kind::transport, address,
         fmt::format("{}: short read from {}: {} of {} bytes", description(), format_address(address), collected,
                     out.size()));
}

void Mcp2221Bridge::write(std::uint8_t address, std::span<const std::uint8_t> data) {
  ensure_usable();
  wait_engine(address, m::state_idle, send_write(m::cmd_i2c_write, address, data));
}

void Mcp2221Bridge::read(std::uint8_t address, std::span<std::uint8_t> data) {
  ensure_usable();
  receive(m::cmd_i2c_read, address, data);
}

void Mcp2221Bridge::write_read(std::uint8_t address, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) {
  ensure_usable();
  // No status poll between the halves (as Linux does): a NACK of the write shows in the read's replies.
  (void)send_write(m::cmd_i2c_write_no_stop, address, tx);
  receive(m::cmd_i2c_read_repeated_start, address, rx);
}

}  // namespace hh::sensors

// SPDX-License-Identifier: MIT
#include "cage/modbus_bus.hpp"

#include <cerrno>
#include <cmath>
#include <thread>

#include <fmt/format.h>
#include <modbus/modbus.h>
#include <sys/file.h>
#include <sys/ioctl.h>

#include "common/errors.hpp"

namespace hh::cage {
namespace {

bool is_exception(int err) { return err > MODBUS_ENOBASE && err <= EMBXGTAR; }

// Errors after which the link itself is suspect: reopen it before the next attempt.
bool is_link_error(int err) {
  switch (err) {
    case ECONNRESET:
    case ECONNREFUSED:
    case ECONNABORTED:
    case EPIPE:
    case ENOTCONN:
    case EBADF:
    case EIO:
    case ENXIO:
    case ENOENT:
    case ENODEV:
    case EHOSTUNREACH:
    case ENETUNREACH:
      return true;
    default:
      return false;
  }
}

void split_seconds(double s, std::uint32_t& sec, std::uint32_t& usec) {
  const double whole = std::floor(s);
  sec = static_cast<std::uint32_t>(whole);
  usec = static_cast<std::uint32_t>(std::lround((s - whole) * 1e6));
  if (usec >= 1000000) {
    ++sec;
    usec -= 1000000;
  }
}

}  // namespace

std::string_view modbus_exception_name(int code) {
  switch (code) {
    case 1:
      return "illegal function";
    case 2:
      return "illegal data address";
    case 3:
      return "illegal data value";
    case 4:
      return "server device failure";
    case 5:
      return "acknowledge";
    case 6:
      return "server device busy";
    case 7:
      return "negative acknowledge";
    case 8:
      return "memory parity error";
    case 10:
      return "gateway path unavailable";
    case 11:
      return "gateway target device failed to respond";
    default:
      return "unknown exception";
  }
}

double rtu_frame_gap_s(int baud) { return baud > 19200 ? 1.75e-3 : 3.5 * 11.0 / baud; }

ModbusBus::ModbusBus(const ModbusEndpoint& endpoint, BusSettings settings, Clock& clock, EventSink sink)
    : endpoint_(endpoint), name_(endpoint.bus_key()), settings_(settings), clock_(clock), sink_(std::move(sink)) {
  if (endpoint_.transport == ModbusEndpoint::Transport::rtu)
    frame_gap_s_ = settings_.rtu_frame_gap_s.value_or(rtu_frame_gap_s(endpoint_.baud));
}

void ModbusBus::keep_frame_gap() {
  if (frame_gap_s_ <= 0 || last_frame_end_ == std::chrono::steady_clock::time_point{}) return;
  const auto until = last_frame_end_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                           std::chrono::duration<double>(frame_gap_s_));
  std::this_thread::sleep_until(until);  // a couple of milliseconds at most: not cut short by a stop request
}

ModbusBus::~ModbusBus() { close_link(); }

void ModbusBus::emit(EventKind kind, std::string message) {
  if (sink_) sink_(CageEvent{clock_.now_s(), kind, name_, std::move(message)});
}

void ModbusBus::close_link() {
  if (ctx_) {
    modbus_close(ctx_);
    modbus_free(ctx_);
    ctx_ = nullptr;
  }
  connected_ = false;
}

void ModbusBus::claim_serial_port() {
  // Two processes on one RS-485 port interleave their frames and both believe they own the supplies. TIOCEXCL
  // makes later open()s fail with EBUSY (tty_ioctl(4); root is exempt) and the flock, which root honours too,
  // refuses a second harness. Both go with the link when it closes.
  const int fd = modbus_get_socket(ctx_);
  if (fd < 0) return;
  (void)ioctl(fd, TIOCEXCL);
  if (flock(fd, LOCK_EX | LOCK_NB) == 0 || errno != EWOULDBLOCK) return;
  close_link();
  throw_port_in_use();
}

void ModbusBus::throw_port_in_use() const {
  throw InputError(
      fmt::format("{}: the serial port is in use by another process (is another harness driving "
                  "this cage?); refusing to share it",
                  endpoint_.device));
}

bool ModbusBus::ensure_connected(std::string& error) {
  if (connected_) return true;
  if (!ctx_) {
    if (endpoint_.transport == ModbusEndpoint::Transport::rtu)
      ctx_ = modbus_new_rtu(endpoint_.device.c_str(), endpoint_.baud, endpoint_.parity, endpoint_.data_bits,
                            endpoint_.stop_bits);
    else
      ctx_ = modbus_new_tcp_pi(endpoint_.host.c_str(), endpoint_.port.c_str());
    if (!ctx_) {
      error = fmt::format("cannot create a libmodbus context: {}", modbus_strerror(errno));
      return false;
    }
    std::uint32_t sec = 0, usec = 0;
    split_seconds(settings_.response_timeout_s, sec, usec);
    modbus_set_response_timeout(ctx_, sec, usec);
    modbus_set_byte_timeout(ctx_, sec, usec);
    modbus_set_error_recovery(ctx_, MODBUS_ERROR_RECOVERY_NONE);  // recovery is ours: counted, reported, bounded
  }
  if (modbus_connect(ctx_) == -1) {
    const int err = errno;
    error = fmt::format("cannot connect: {}", modbus_strerror(err));
    modbus_free(ctx_);
    ctx_ = nullptr;
    if (err == EBUSY && endpoint_.transport == ModbusEndpoint::Transport::rtu) throw_port_in_use();
    return false;
  }
  if (endpoint_.transport == ModbusEndpoint::Transport::rtu) claim_serial_port();
  connected_ = true;
  if (was_connected_) {
    ++stats_.reconnects;
    emit(EventKind::reconnect, fmt::format("reconnected to {}", name_));
  }
  was_connected_ = true;
  return true;
}

void ModbusBus::pace(int unit) {
  const auto interval = min_interval_s_.find(unit);
  const auto last = last_query_s_.find(unit);
  if (interval == min_interval_s_.end() || last == last_query_s_.end()) return;
  const double wait = last->second + interval->second - clock_.now_s();
  if (wait > 0) clock_.sleep_through_s(wait);  // also during the safe stop: a Riden drops queries sent faster
}

template <class Op>
void ModbusBus::transact(int unit, std::string_view who, const std::string& what, Op&& op) {
  std::lock_guard lock(mutex_);
  const std::string where = endpoint_.with_unit(unit).text();
  std::string last_error;
  const auto override = unit_retries_.find(unit);
  const int attempts = one_try_when_silent_ && silent_ ? 1
                                                       : 1 + (all_retries_                      ? *all_retries_
                                                              : override != unit_retries_.end() ? override->second
                                                                                                : settings_.retries);
  bool replied = false;  // some attempt got bytes back: the line is alive, whatever they said
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (attempt > 0) {
      ++stats_.retries;
      const double backoff = settings_.retry_backoff_s * std::pow(2.0, attempt - 1);
      emit(EventKind::retry, fmt::format("{} ({}): {} failed ({}); retry {}/{} after {:.3f} s", who, where, what,
                                         last_error, attempt, attempts - 1, backoff));
      clock_.sleep_through_s(backoff);
    }
    pace(unit);
    if (!ensure_connected(last_error)) {
      last_query_s_[unit] = clock_.now_s();
      continue;
    }
    modbus_set_slave(ctx_, unit);
    keep_frame_gap();
    errno = 0;
    const int rc = op(ctx_);
    const int err = errno;
    last_frame_end_ = std::chrono::steady_clock::now();
    last_query_s_[unit] = clock_.now_s();
    ++stats_.transactions;
    if (rc >= 0) {
      silent_ = false;
      return;
    }
    ++stats_.failures;
    if (is_exception(err)) {
      silent_ = false;
      replied = true;
      const int code = err - MODBUS_ENOBASE;
      last_error = fmt::format("exception {:02X} ({})", code, modbus_exception_name(code));
      if (err == EMBXSBUSY) continue;
      throw HardwareError(fmt::format("{} ({}): {} in reply to {}", who, where, last_error, what));
    }
    if (err != ETIMEDOUT && !is_link_error(err)) replied = true;  // a corrupted or malformed reply
    last_error =
        err == ETIMEDOUT ? std::string("no reply within the response timeout") : std::string(modbus_strerror(err));
    // Over TCP a late reply would answer the next request: drop the connection so it lands on a dead socket.
    if (is_link_error(err) || endpoint_.transport == ModbusEndpoint::Transport::tcp)
      close_link();
    else
      modbus_flush(ctx_);
  }
  silent_ = !replied;
  throw HardwareError(fmt::format("{} ({}): no valid reply to {} after {} attempt{} (last: {})", who, where, what,
                                  attempts, attempts == 1 ? "" : "s", last_error));
}

std::vector<std::uint16_t> ModbusBus::read_registers(int unit, int function, int address, int count,
                                                     std::string_view who) {
  std::vector<std::uint16_t> out(static_cast<std::size_t>(count));
  const std::string what =
      fmt::format("read of {} register{} {}{}", function == 4 ? "input" : "holding", count == 1 ? "" : "s", address,
                  count == 1 ? std::string() : fmt::format("..{}", address + count - 1));
  transact(unit, who, what, [&](_modbus* ctx) {
    return function == 4 ? modbus_read_input_registers(ctx, address, count, out.data())
                         : modbus_read_registers(ctx, address, count, out.data());
  });
  return out;
}

void ModbusBus::write_register(int unit, int address, std::uint16_t value, std::string_view who) {
  transact(unit, who, fmt::format("write of register {} = {}", address, value),
           [&](_modbus* ctx) { return modbus_write_register(ctx, address, value); });
}

void ModbusBus::write_registers(int unit, int address, const std::vector<std::uint16_t>& values,
                                std::string_view who) {
  transact(unit, who,
           fmt::format("write of registers {}..{} = {}", address, address + static_cast<int>(values.size()) - 1,
                       fmt::join(values, ", ")),
           [&](_modbus* ctx) {
             return modbus_write_registers(ctx, address, static_cast<int>(values.size()), values.data());
           });
}

std::vector<bool> ModbusBus::read_coils(int unit, int address, int count, std::string_view who) {
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(count));
  transact(unit, who, fmt::format("read of coils {}..{}", address, address + count - 1),
           [&](_modbus* ctx) { return modbus_read_bits(ctx, address, count, raw.data()); });
  return {raw.begin(), raw.end()};
}

void ModbusBus::write_coil(int unit, int address, bool on, std::string_view who) {
  transact(unit, who, fmt::format("write of coil {} = {}", address, on ? "on" : "off"),
           [&](_modbus* ctx) { return modbus_write_bit(ctx, address, on ? 1 : 0); });
}

void ModbusBus::set_min_query_interval(int unit, double interval_s) {
  std::lock_guard lock(mutex_);
  min_interval_s_[unit] = interval_s;
}

void ModbusBus::set_unit_retries(int unit, int retries) {
  std::lock_guard lock(mutex_);
  if (retries < 0)
    unit_retries_.erase(unit);
  else
    unit_retries_[unit] = retries;
}

void ModbusBus::set_all_retries(int retries) {
  std::lock_guard lock(mutex_);
  if (retries < 0) {
    all_retries_.reset();
    unit_retries_.clear();
  } else {
    all_retries_ = retries;
  }
}

bool ModbusBus::silent() const {
  std::lock_guard lock(mutex_);
  return silent_;
}

void ModbusBus::set_one_try_when_silent(bool on) {
  std::lock_guard lock(mutex_);
  one_try_when_silent_ = on;
}

BusStats ModbusBus::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::shared_ptr<ModbusBus> ModbusBusPool::bus(const ModbusEndpoint& endpoint) {
  auto& slot = buses_[endpoint.bus_key()];
  if (!slot) {
    slot = std::make_shared<ModbusBus>(endpoint, settings_, clock_, sink_);
    slot->set_one_try_when_silent(one_try_when_silent_);
  }
  return slot;
}

void ModbusBusPool::set_one_try_when_silent(bool on) {
  one_try_when_silent_ = on;
  for (const auto& [key, bus] : buses_) bus->set_one_try_when_silent(on);
}

std::vector<std::shared_ptr<ModbusBus>> ModbusBusPool::buses() const {
  std::vector<std::shared_ptr<ModbusBus>> out;
  for (const auto& [key, bus] : buses_) out.push_back(bus);
  return out;
}

}  // namespace hh::cage

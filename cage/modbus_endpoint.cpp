// SPDX-License-Identifier: MIT
#include "cage/modbus_endpoint.hpp"

#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

namespace hh::cage {
namespace {

int to_int(std::string_view key, std::string_view value, int lo, int hi) {
  int out = 0;
  const auto* end = value.data() + value.size();
  const auto [ptr, ec] = std::from_chars(value.data(), end, out);
  if (ec != std::errc() || ptr != end || value.empty())
    throw std::invalid_argument(fmt::format("'{}={}': not an integer", key, value));
  if (out < lo || out > hi)
    throw std::invalid_argument(fmt::format("'{}={}': must be in [{}, {}]", key, value, lo, hi));
  return out;
}

}  // namespace

std::string ModbusEndpoint::bus_key() const {
  if (transport == Transport::tcp) return fmt::format("tcp:{}:{}", host, port);
  return fmt::format("rtu:{}?baud={}&parity={}&data_bits={}&stop_bits={}", device, baud, parity, data_bits,
                     stop_bits);
}

std::string ModbusEndpoint::text() const {
  if (transport == Transport::tcp) return fmt::format("tcp:{}:{}?unit={}", host, port, unit);
  return fmt::format("rtu:{}?baud={}&parity={}&data_bits={}&stop_bits={}&slave={}", device, baud, parity, data_bits,
                     stop_bits, unit);
}

ModbusEndpoint ModbusEndpoint::with_unit(int unit_id) const {
  ModbusEndpoint copy = *this;
  copy.unit = unit_id;
  return copy;
}

ModbusEndpoint parse_endpoint(std::string_view text) {
  ModbusEndpoint e;
  std::string_view rest;
  if (text.starts_with("rtu:")) {
    e.transport = ModbusEndpoint::Transport::rtu;
    rest = text.substr(4);
  } else if (text.starts_with("tcp:")) {
    e.transport = ModbusEndpoint::Transport::tcp;
    rest = text.substr(4);
  } else {
    throw std::invalid_argument(
        fmt::format("'{}': must start with 'rtu:' (e.g. rtu:/dev/ttyUSB0?baud=115200&slave=1) or 'tcp:' "
                    "(e.g. tcp:127.0.0.1:1502?unit=1)",
                    text));
  }
  std::string_view query;
  if (const auto q = rest.find('?'); q != std::string_view::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  if (e.transport == ModbusEndpoint::Transport::rtu) {
    if (rest.empty()) throw std::invalid_argument(fmt::format("'{}': no serial device after 'rtu:'", text));
    e.device = std::string(rest);
  } else {
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos || colon == 0 || colon + 1 == rest.size())
      throw std::invalid_argument(fmt::format("'{}': expected tcp:HOST:PORT", text));
    e.host = std::string(rest.substr(0, colon));
    e.port = std::string(rest.substr(colon + 1));
    to_int("port", e.port, 1, 65535);
  }
  bool unit_given = false;
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const auto eq = item.find('=');
    if (eq == std::string_view::npos)
      throw std::invalid_argument(fmt::format("'{}': option '{}' has no '='", text, item));
    const std::string_view key = item.substr(0, eq);
    const std::string_view value = item.substr(eq + 1);
    const bool rtu = e.transport == ModbusEndpoint::Transport::rtu;
    if (rtu && key == "slave") {
      e.unit = to_int(key, value, 1, 247);
      unit_given = true;
    } else if (!rtu && key == "unit") {
      e.unit = to_int(key, value, 0, 255);
      unit_given = true;
    } else if (rtu && key == "baud") {
      e.baud = to_int(key, value, 300, 4000000);
    } else if (rtu && key == "parity") {
      if (value == "N" || value == "none")  // not-vocabulary: a parity
        e.parity = 'N';
      else if (value == "E" || value == "even")
        e.parity = 'E';
      else if (value == "O" || value == "odd")
        e.parity = 'O';
      else
        throw std::invalid_argument(fmt::format("'parity={}': must be N, E or O", value));
    } else if (rtu && key == "data_bits") {
      e.data_bits = to_int(key, value, 7, 8);
    } else if (rtu && key == "stop_bits") {
      e.stop_bits = to_int(key, value, 1, 2);
    } else {
      throw std::invalid_argument(fmt::format("'{}': unknown option '{}' (known: {})", text, key,
                                              rtu ? "baud, parity, data_bits, stop_bits, slave" : "unit"));
    }
  }
  if (!unit_given)
    throw std::invalid_argument(fmt::format("'{}': give the unit: {}", text,
                                            e.transport == ModbusEndpoint::Transport::rtu ? "?slave=N" : "?unit=N"));
  return e;
}

}  // namespace hh::cage

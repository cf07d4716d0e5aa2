// SPDX-License-Identifier: MIT
#pragma once
// One Modbus bus (a serial line or a TCP connection to a gateway) shared by the units on it, driven through
// libmodbus. On a serial line the next frame, to whichever unit, leaves no sooner than the RTU inter-frame gap
// after the previous one ended. Every transaction has an explicit response timeout, bounded retries with doubling
// backoff on a timeout or a corrupted frame, a reconnect after a dropped link or a vanished serial port, and respects
// the unit's query rate. An exception reply is not retried (except "busy"): it is thrown with the register and the
// code. Every failure is thrown as hh::HardwareError; every retry and reconnect is reported as an event.
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cage/cage_config.hpp"
#include "cage/cage_event.hpp"
#include "cage/modbus_endpoint.hpp"
#include "common/clock.hpp"

struct _modbus;  // NOLINT(bugprone-reserved-identifier): libmodbus's modbus_t, not a name of ours

namespace hh::cage {

struct BusStats {
  std::uint64_t transactions = 0;  // requests sent
  std::uint64_t failures = 0;      // requests without a valid reply
  std::uint64_t retries = 0;
  std::uint64_t reconnects = 0;
};

class ModbusBus {
 public:
  // `endpoint` names the bus; its unit is ignored (each call names its unit).
  ModbusBus(const ModbusEndpoint& endpoint, BusSettings settings, Clock& clock, EventSink sink = {});
  ~ModbusBus();
  ModbusBus(const ModbusBus&) = delete;
  ModbusBus& operator=(const ModbusBus&) = delete;

  // function 3 (holding) or 4 (input registers). `who` names the device in messages ("supply x").
  [[nodiscard]] std::vector<std::uint16_t> read_registers(int unit, int function, int address, int count,
                                                          std::string_view who);
  void write_register(int unit, int address, std::uint16_t value, std::string_view who);  // FC 0x06
  void write_registers(int unit, int address, const std::vector<std::uint16_t>& values,
                       std::string_view who);                                                          // FC 0x10
  [[nodiscard]] std::vector<bool> read_coils(int unit, int address, int count, std::string_view who);  // FC 0x01
  void write_coil(int unit, int address, bool on, std::string_view who);                               // FC 0x05

  // The unit answers at most one query per interval (Clock time).
  void set_min_query_interval(int unit, double interval_s);
  // Retries for one unit from now on (the safe stop sets 0 for a unit that stays silent, so it cannot hold up the
  // others); a negative value restores the bus's setting.
  void set_unit_retries(int unit, int retries);
  // The same for every unit on the bus (negative: each back to the bus's setting, unit overrides dropped).
  void set_all_retries(int retries);
  // The last transaction got no reply at all: every attempt timed out or could not even open the link (a line
  // gone quiet, a gateway or a serial adapter gone). A reply of any kind (data, an exception, a corrupted
  // frame) clears it.
  [[nodiscard]] bool silent() const;
  // While on, a transaction on a silent bus gets one attempt: the safe stop and `cage off` turn it on, so that
  // after the first unanswered transaction on a line every other device on it costs one response timeout, not
  // its full retries. The first answer on the line brings the retries back.
  void set_one_try_when_silent(bool on);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] BusStats stats() const;
  // RTU: the silence kept between frames (settings, else 3.5 characters at the baud); 0 over TCP.
  [[nodiscard]] double frame_gap_s() const { return frame_gap_s_; }

 private:
  template <class Op>
  void transact(int unit, std::string_view who, const std::string& what, Op&& op);
  bool ensure_connected(std::string& error);
  void close_link();
  // RTU: takes the serial port for this process alone; throws hh::InputError when another process has it.
  void claim_serial_port();
  [[noreturn]] void throw_port_in_use() const;
  void pace(int unit);
  void keep_frame_gap();
  void emit(EventKind kind, std::string message);

  ModbusEndpoint endpoint_;
  std::string name_;
  BusSettings settings_;
  Clock& clock_;
  EventSink sink_;
  mutable std::mutex mutex_;
  _modbus* ctx_ = nullptr;
  bool connected_ = false;
  bool was_connected_ = false;
  bool silent_ = false;
  bool one_try_when_silent_ = false;
  std::optional<int> all_retries_;
  std::map<int, double> min_interval_s_;
  std::map<int, double> last_query_s_;
  std::map<int, int> unit_retries_;
  BusStats stats_;
  double frame_gap_s_ = 0;
  // The wire runs in real time whatever the Clock is, so the gap is kept on the steady clock.
  std::chrono::steady_clock::time_point last_frame_end_{};
};

// The buses of one cage, shared by endpoint: three supplies and a relay board behind one gateway are one bus.
class ModbusBusPool {
 public:
  ModbusBusPool(BusSettings settings, Clock& clock, EventSink sink = {})
      : settings_(settings), clock_(clock), sink_(std::move(sink)) {}
  [[nodiscard]] std::shared_ptr<ModbusBus> bus(const ModbusEndpoint& endpoint);
  [[nodiscard]] std::vector<std::shared_ptr<ModbusBus>> buses() const;
  // ModbusBus::set_one_try_when_silent for every bus, those made later included.
  void set_one_try_when_silent(bool on);

 private:
  BusSettings settings_;
  bool one_try_when_silent_ = false;
  Clock& clock_;
  EventSink sink_;
  std::map<std::string, std::shared_ptr<ModbusBus>> buses_;
};

// "illegal data address" for exception code 2, etc.
[[nodiscard]] std::string_view modbus_exception_name(int code);
// The RTU inter-frame silence at `baud`: 3.5 characters of 11 bits (start, 8 data, parity or a second stop,
// stop), and a fixed 1.75 ms above 19 200 Bd (Modbus over Serial Line V1.02, 2.5.1.1).
[[nodiscard]] double rtu_frame_gap_s(int baud);

}  // namespace hh::cage

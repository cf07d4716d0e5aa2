// SPDX-License-Identifier: MIT
#pragma once
// The network side of the simulated cage: real libmodbus servers. One Modbus TCP server answers as a
// TCP-to-RS-485 gateway would (any unit id on one port), and/or the same bus is served as Modbus RTU on a
// pseudo-terminal pair. Requests are received with modbus_receive (TCP: each whole frame, cut by its MBAP
// length without waiting, so that a slow client holds nobody else) and answered with modbus_reply into a
// capture socket, so that a fault can hold the reply back, delay it or corrupt it before it goes out.
//
// RTU detail: a libmodbus RTU server drops frames addressed to another slave, so the bytes from the pty go
// through a socket pair on which the server peeks the address byte and sets its slave id before receiving.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

typedef struct _modbus modbus_t;  // NOLINT(bugprone-reserved-identifier): libmodbus's name, not ours

namespace hh::cage::sim {

struct ReplyPlan {
  bool send = true;         // false: swallow the reply (or there is none)
  double delay_s = 0;       // real time
  bool corrupt = false;     // RTU: flip the CRC; TCP: break the MBAP transaction id
  bool disconnect = false;  // TCP: close this connection; RTU: the serial port vanishes and comes back
};

struct Request {
  const std::uint8_t* bytes = nullptr;  // as libmodbus received it (header + PDU [+ CRC])
  int length = 0;
  int header_length = 0;  // 7 for TCP, 1 for RTU
  bool rtu = false;
  [[nodiscard]] int unit() const { return bytes[header_length - 1]; }
  [[nodiscard]] int function() const { return bytes[header_length]; }
  [[nodiscard]] int address() const;
  [[nodiscard]] int count() const;  // registers/coils the request covers (1 for FC 05/06)
};

// Called on the server thread for every complete request; may call modbus_reply/modbus_reply_exception on ctx.
using RequestHandler = std::function<ReplyPlan(modbus_t* ctx, const Request& request)>;

struct ServerOptions {
  bool tcp = true;
  std::string tcp_host = "127.0.0.1";
  int tcp_port = 0;  // 0: an ephemeral port (see tcp_port())
  // Bind only when tcp_host RESOLVES to a loopback address (127.0.0.0/8): a name such as "127.evil.example"
  // may resolve anywhere. hh::InputError otherwise.
  bool loopback_only = true;
  bool rtu = false;
  std::string rtu_link;     // a symlink to the pty that follows it when it vanishes and comes back ("" none)
  std::set<int> rtu_units;  // slave ids served on the RTU line (others are silence, as on a real bus)
};

class ModbusSimServer {
 public:
  ModbusSimServer(ServerOptions options, RequestHandler handler);
  ~ModbusSimServer();
  ModbusSimServer(const ModbusSimServer&) = delete;
  ModbusSimServer& operator=(const ModbusSimServer&) = delete;

  [[nodiscard]] int tcp_port() const { return tcp_port_; }
  // The pty slave's path (/dev/pts/N); changes when the port vanishes and comes back.
  [[nodiscard]] std::string rtu_device() const;
  [[nodiscard]] const std::string& rtu_link() const { return options_.rtu_link; }
  [[nodiscard]] std::uint64_t requests() const { return requests_.load(); }
  // RTU: the silence the line saw between the end of each reply and the first byte of the request after it
  // (real time, seconds; the first 10 000).
  [[nodiscard]] std::vector<double> rtu_request_gaps_s() const;

 private:
  void serve();
  void forward_rtu();
  void open_pty();
  void close_pty();
  void process(modbus_t* ctx, const std::uint8_t* req, int length, bool rtu, int client_fd);
  bool wait_or_stop(double seconds);
  void drop_client(int fd);  // closes a TCP client's connection
  void receive_tcp(int fd);  // reads what a TCP client sent, answers each whole frame

  ServerOptions options_;
  RequestHandler handler_;
  int tcp_port_ = 0;
  int listen_fd_ = -1;
  std::vector<int> clients_;
  std::map<int, std::vector<std::uint8_t>> pending_;  // each TCP client's bytes not yet a whole frame
  int wake_[2] = {-1, -1};
  int capture_[2] = {-1, -1};     // [0] libmodbus writes replies here, [1] we read them back
  int rtu_pair_[2] = {-1, -1};    // [0] the forwarder writes pty bytes here, [1] libmodbus reads them
  int frame_pair_[2] = {-1, -1};  // TCP: [0] receive_tcp writes one whole frame here, [1] libmodbus reads it
  std::atomic<int> pty_master_{-1};
  int pty_slave_keep_ = -1;  // held open so the master never sees a hang-up between client sessions
  mutable std::mutex pty_mutex_;
  std::string pty_path_;
  // Guarded by pty_mutex_: when the last reply went out, and the gaps measured so far.
  std::chrono::steady_clock::time_point last_reply_end_{};
  bool gap_open_ = false;
  std::vector<double> gaps_s_;
  modbus_t* tcp_ctx_ = nullptr;
  modbus_t* rtu_ctx_ = nullptr;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> requests_{0};
  std::thread server_thread_;
  std::thread forward_thread_;
};

}  // namespace hh::cage::sim

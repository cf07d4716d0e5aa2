// SPDX-License-Identifier: MIT
#pragma once
// The live view's sockets. cpp-httplib gives each accepted connection a pool thread for its whole life, so 200
// idle connections (or a dozen clients sending a request a byte at a time) held every thread and the page and
// the buttons no longer answered. Here one poll(2) thread owns every connection until its request has arrived
// whole — no thread waits on a client — and writes every non-stream answer without blocking:
//   - a request's bytes (headers, and a body up to its Content-Length) must all arrive within request_timeout of
//     the connection (the idle timeout: a connection that sends nothing, or too slowly, is closed);
//   - at most max_per_client connections per remote address and max_connections in all are held; a new
//     connection beyond either cap closes the holder's oldest one that has not been answered yet (idle first),
//     so a flood evicts its own connections and a browser's request, which arrives at once, gets through;
//   - a whole request goes to one of a few worker threads, which run cpp-httplib's request processing on the
//     bytes in memory and hand the answer back to the poll thread: a client that does not read delays nobody;
//   - a request the admission callback calls a stream (an authorised GET /events) gets a thread of its own, at
//     most max_streams of them, and writes to its socket directly, each write bounded by write_timeout.
// One request per connection (`Connection: close`); IPv4.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "live/httplib.hpp"

namespace hh::live {

// What the front end reads of a request before it decides where it goes.
struct RequestHead {
  std::string method;
  std::string target;                          // as sent: path and query
  std::string path;                            // the target before '?'
  std::string query;                           // after '?'
  std::map<std::string, std::string> headers;  // names in lower case; a repeated header keeps its first value
  [[nodiscard]] std::string header(const std::string& lower_name) const;
};

struct HttpFrontOptions {
  int workers = 4;
  int max_streams = 4;
  int max_connections = 512;
  int max_per_client = 256;
  std::chrono::milliseconds request_timeout{2000};
  std::chrono::milliseconds write_timeout{5000};  // an answer, or one write of a stream
  std::size_t max_header_bytes = 8192;
  std::size_t max_body_bytes = std::size_t{64} * 1024;
  int send_buffer_bytes = 0;  // SO_SNDBUF of each connection; 0: the system's (tests: small)
};

struct HttpFrontStats {
  std::uint64_t accepted = 0;
  std::uint64_t evicted = 0;    // closed to make room under a cap
  std::uint64_t timed_out = 0;  // closed because the request did not arrive within request_timeout
  std::uint64_t answered = 0;   // requests answered by the workers
  int held = 0;                 // connections open now (streams included)
  int streams = 0;
};

class HttpFront {
 public:
  // Runs cpp-httplib's request processing for one request on `stream` (reading the request, writing the answer);
  // as_stream: on a stream's own thread, where the answer may go on as long as the feed does.
  using Process = std::function<void(httplib::Stream& stream, bool as_stream)>;
  // True when the request is to be served as a stream, on a thread of its own.
  using IsStream = std::function<bool(const RequestHead& head)>;

  // Binds and listens on ip:port (0: any free port); throws hh::InputError naming the address and the reason.
  HttpFront(const std::string& ip, int port, HttpFrontOptions options, Process process, IsStream is_stream);
  ~HttpFront();
  HttpFront(const HttpFront&) = delete;
  HttpFront& operator=(const HttpFront&) = delete;

  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] HttpFrontStats stats() const;
  // Closes every connection and joins every thread (a stream blocked in a write is shut down, not waited for).
  void stop();

 private:
  enum class State { reading, working, writing, closing };
  struct Connection {
    int fd = -1;
    std::string client;  // remote IPv4 address
    std::chrono::steady_clock::time_point since;
    std::chrono::steady_clock::time_point deadline;
    State state = State::reading;
    std::string in;
    std::size_t wanted = 0;  // bytes of a whole request, once the headers are in
    std::string out;
    std::size_t sent = 0;
  };
  struct Job {
    std::uint64_t id = 0;
    std::string request;
    std::string client;
  };

  void poll_loop();
  void accept_all();
  void make_room(const std::string& client);
  void read_from(std::uint64_t id, Connection& c);
  void dispatch(std::uint64_t id, Connection& c, const RequestHead& head);
  void answer_now(Connection& c, int status, const std::string& reason);
  void write_to(Connection& c);
  void close_connection(std::uint64_t id);
  void worker_loop();
  void run_stream(std::uint64_t serial, int fd, const std::string& request);
  void wake();

  HttpFrontOptions options_;
  Process process_;
  IsStream is_stream_;
  int listen_fd_ = -1;
  int wake_[2] = {-1, -1};
  int port_ = 0;
  std::atomic<bool> stopping_{false};

  // The poll thread's own: no lock.
  std::map<std::uint64_t, Connection> connections_;
  std::uint64_t next_id_ = 1;

  mutable std::mutex mutex_;  // everything below
  std::condition_variable jobs_ready_;
  std::deque<Job> jobs_;
  std::vector<std::pair<std::uint64_t, std::string>> done_;  // answers for the poll thread to write
  std::map<int, std::string> stream_fds_;                    // fd -> client, of the streams being served
  std::map<std::uint64_t, std::thread> stream_threads_;
  std::vector<std::uint64_t> finished_streams_;
  std::uint64_t next_stream_ = 1;
  HttpFrontStats stats_;

  std::thread poll_thread_;
  std::vector<std::thread> workers_;
};

}  // namespace hh::live

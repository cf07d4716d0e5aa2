// SPDX-License-Identifier: MIT
#pragma once
// The one place the campaign and the live view's server threads meet: a bounded, lock-protected buffer of
// events (each one JSON object, numbered). The campaign publishes and never waits: publishing takes the lock
// for a push and, when full, drops the oldest event. Readers (one per browser stream) copy what they have not
// seen under the lock and write it to their socket outside it, so a slow or vanished browser holds only its
// own server thread. A reader that fell behind the oldest kept event is told so (a gap) and resyncs.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace hh::live {

struct LiveEvent {
  std::uint64_t id = 0;  // 1, 2, ...
  std::string type;      // plan, progress, setpoint, fit, warning, hold, status
  std::string data;      // one JSON object, no newline
};

class LiveFeed {
 public:
  explicit LiveFeed(std::size_t capacity = 4096);

  // The campaign's side: never blocks on a reader. A sticky event (the plan, the final status) is also kept
  // apart from the ring, so a browser that connects late still receives it first.
  void publish(std::string type, std::string data, bool sticky = false);
  // No more events: streams end once they have written the last one.
  void close();

  struct Batch {
    std::vector<std::shared_ptr<const LiveEvent>> events;  // ids > after, oldest first
    bool gap = false;                                      // events after `after` were dropped before this read
    bool closed = false;                                   // close() was called and nothing is left after these
  };
  // Events after `after` (at most max), waiting up to `timeout` for one when there is none.
  [[nodiscard]] Batch read_after(std::uint64_t after, std::size_t max, std::chrono::milliseconds timeout) const;
  // The sticky events, oldest first (what a new stream starts with), and the id a stream continues after.
  [[nodiscard]] std::vector<std::shared_ptr<const LiveEvent>> sticky() const;
  [[nodiscard]] std::uint64_t last_id() const;
  [[nodiscard]] std::uint64_t oldest_id() const;  // of the ring; 0 when empty
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  // The latest event of each type, as one JSON object {"type": data, ...} (GET /state).
  [[nodiscard]] std::string state_json() const;

  // Readers register so that the program can give them a moment to write the final events before it exits.
  [[nodiscard]] int add_reader();
  void reader_delivered(int reader, std::uint64_t id);
  void remove_reader(int reader);
  [[nodiscard]] int readers() const;
  // Waits (at most `timeout`) until every reader delivered the last event or went away. True when they did.
  bool wait_delivered(std::chrono::milliseconds timeout) const;

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::vector<std::shared_ptr<const LiveEvent>> ring_;  // circular, capacity_ slots
  std::size_t head_ = 0;                                // slot of the oldest event
  std::size_t count_ = 0;
  std::uint64_t next_id_ = 1;
  bool closed_ = false;
  std::vector<std::shared_ptr<const LiveEvent>> sticky_;
  std::map<std::string, std::shared_ptr<const LiveEvent>> latest_;
  std::map<int, std::uint64_t> readers_;  // reader -> last id delivered
  int next_reader_ = 1;
};

}  // namespace hh::live

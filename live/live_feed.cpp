// SPDX-License-Identifier: MIT
#include "live/live_feed.hpp"

#include <algorithm>
#include <stdexcept>

namespace hh::live {

LiveFeed::LiveFeed(std::size_t capacity) : capacity_(capacity), ring_(capacity) {
  if (capacity == 0) throw std::invalid_argument("LiveFeed: capacity 0");
}

void LiveFeed::publish(std::string type, std::string data, bool sticky) {
  // The event is built outside the lock; inside, only pointer moves.
  auto event = std::make_shared<LiveEvent>();
  event->type = std::move(type);
  event->data = std::move(data);
  {
    const std::lock_guard lock(mutex_);
    if (closed_) return;
    event->id = next_id_++;
    std::shared_ptr<const LiveEvent> e = std::move(event);
    if (count_ == capacity_) {
      ring_[head_] = e;  // the oldest goes
      head_ = (head_ + 1) % capacity_;
    } else {
      ring_[(head_ + count_) % capacity_] = e;
      ++count_;
    }
    latest_[e->type] = e;
    if (sticky) sticky_.push_back(std::move(e));
  }
  changed_.notify_all();
}

void LiveFeed::close() {
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

LiveFeed::Batch LiveFeed::read_after(std::uint64_t after, std::size_t max, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return closed_ || next_id_ - 1 > after; });
  Batch b;
  if (count_ > 0) {
    const std::uint64_t oldest = ring_[head_]->id;
    b.gap = after + 1 < oldest;
    const std::uint64_t from = std::max(after + 1, oldest);
    for (std::uint64_t id = from; id < next_id_ && b.events.size() < max; ++id)
      b.events.push_back(ring_[(head_ + static_cast<std::size_t>(id - oldest)) % capacity_]);
  }
  const std::uint64_t through = b.events.empty() ? after : b.events.back()->id;
  b.closed = closed_ && through >= next_id_ - 1;  // (an `after` beyond the last id, too)
  return b;
}

std::vector<std::shared_ptr<const LiveEvent>> LiveFeed::sticky() const {
  const std::lock_guard lock(mutex_);
  return sticky_;
}

std::uint64_t LiveFeed::last_id() const {
  const std::lock_guard lock(mutex_);
  return next_id_ - 1;
}

std::uint64_t LiveFeed::oldest_id() const {
  const std::lock_guard lock(mutex_);
  return count_ ? ring_[head_]->id : 0;
}

std::size_t LiveFeed::size() const {
  const std::lock_guard lock(mutex_);
  return count_;
}

std::string LiveFeed::state_json() const {
  std::map<std::string, std::shared_ptr<const LiveEvent>> latest;
  {
    const std::lock_guard lock(mutex_);
    latest = latest_;
  }
  std::string out = "{";
  for (const auto& [type, e] : latest) {
    if (out.size() > 1) out += ',';
    out += '"' + type + "\":" + e->data;  // types are the publisher's own identifiers
  }
  return out + "}";
}

int LiveFeed::add_reader() {
  const std::lock_guard lock(mutex_);
  const int id = next_reader_++;
  readers_[id] = 0;
  return id;
}

void LiveFeed::reader_delivered(int reader, std::uint64_t id) {
  {
    const std::lock_guard lock(mutex_);
    const auto it = readers_.find(reader);
    if (it != readers_.end()) it->second = std::max(it->second, id);
  }
  changed_.notify_all();
}

void LiveFeed::remove_reader(int reader) {
  {
    const std::lock_guard lock(mutex_);
    readers_.erase(reader);
  }
  changed_.notify_all();
}

int LiveFeed::readers() const {
  const std::lock_guard lock(mutex_);
  return static_cast<int>(readers_.size());
}

bool LiveFeed::wait_delivered(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] {
    return std::all_of(readers_.begin(), readers_.end(), [&](const auto& r) { return r.second + 1 >= next_id_; });
  });
}

}  // namespace hh::live

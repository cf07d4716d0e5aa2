// SPDX-License-Identifier: MIT
#include "sensors/scalar_reference.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/stop_signal.hpp"

namespace hh::sensors {
namespace {

using Clock = std::chrono::steady_clock;

[[noreturn]] void bad(const std::string& spec, const std::string& message) {
  throw InputError(fmt::format("scalar reference {}: {}", echo(spec, 200), message));
}

double number_item(const std::string& spec, const std::string& key, const std::string& value, double lo, double hi) {
  const auto x = parse_decimal(value);
  if (!x || *x < lo || *x > hi)
    bad(spec, fmt::format("{}={}: must be a number in [{}, {}]", key, echo(value), lo, hi));
  return *x;
}

int whole_item(const std::string& spec, const std::string& key, const std::string& value, double lo, double hi) {
  const double x = number_item(spec, key, value, lo, hi);
  if (x != std::floor(x)) bad(spec, fmt::format("{}={}: a whole number from {}", key, echo(value), lo));
  return static_cast<int>(x);
}

// How many lines in a row may hold no usable reading (headers, "no lock") before the instrument is refused.
constexpr int kMaxUnusable = 5;
// Received lines kept for the reader (at 5 Hz, over 3 minutes): the oldest go first.
constexpr std::size_t kMaxQueued = 1024;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

ScalarReferenceSpec parse_scalar_reference_spec(const std::string& text) {
  ScalarReferenceSpec spec;
  spec.text = text;
  std::string head = text;
  std::string query;
  if (const auto q = text.find('?'); q != std::string::npos) {
    head = text.substr(0, q);
    query = text.substr(q + 1);
  }
  if (head == "sim") {  // not-vocabulary: the spec's head
    spec.kind = ScalarReferenceSpec::Kind::sim;
    spec.sigma_uT = 1e-5;
  } else if (head.starts_with("serial:") && head.size() > 7) {
    spec.kind = ScalarReferenceSpec::Kind::serial;
    spec.serial.device = head.substr(7);
  } else {
    bad(text,
        "must be serial:DEVICE[?baud=9600&column=N&unit=nT&sigma_nT=0.1&timeout_s=3&...&pattern=REGEX] or "
        "sim[?noise_nT=0.01&seed=N]");
  }
  const bool sim = spec.kind == ScalarReferenceSpec::Kind::sim;
  while (!query.empty()) {
    std::string item;
    if (query.starts_with("pattern=")) {  // the rest, '&' included
      item = query;
      query.clear();
    } else {
      const auto amp = query.find('&');
      item = query.substr(0, amp);
      query = amp == std::string::npos ? "" : query.substr(amp + 1);
    }
    const auto eq = item.find('=');
    if (eq == std::string::npos) bad(text, fmt::format("item {} must be KEY=VALUE", echo(item)));
    const std::string key = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    if (sim && key == "noise_nT") {
      spec.sigma_uT = number_item(text, key, value, 1e-6, 1e4) * 1e-3;
    } else if (sim && key == "seed") {
      spec.seed = static_cast<std::uint64_t>(number_item(text, key, value, 0, 9.0e15));
    } else if (!sim && key == "baud") {
      const int baud = whole_item(text, key, value, 1, 1e7);
      try {
        (void)serial_speed(baud);
      } catch (const InputError& e) {
        bad(text, e.what());
      }
      spec.serial.baud = baud;
    } else if (!sim && key == "timeout_s") {
      spec.serial.timeout_s = number_item(text, key, value, 0.01, 3600);
    } else if (!sim && key == "max_line_bytes") {
      spec.serial.max_line_bytes = whole_item(text, key, value, 16, 65536);
    } else if (!sim && key == "sigma_nT") {
      spec.sigma_uT = number_item(text, key, value, 1e-6, 1e4) * 1e-3;
    } else if (!sim && key == "column") {
      spec.format.column = whole_item(text, key, value, 1, 1000);
    } else if (!sim && key == "quality_column") {
      spec.format.quality_column = whole_item(text, key, value, 1, 1000);
    } else if (!sim && key == "min_quality") {
      spec.format.min_quality = number_item(text, key, value, -1e9, 1e9);
    } else if (!sim && key == "window_s") {
      spec.plausibility.window_s = number_item(text, key, value, 0, 3600);
    } else if (!sim && key == "range_uT") {
      const auto comma = value.find(',');
      const double lo = number_item(text, key, value.substr(0, comma), 1e-6, 1e6);
      const double hi = comma == std::string::npos ? -1 : number_item(text, key, value.substr(comma + 1), 1e-6, 1e6);
      if (!(hi > lo)) bad(text, fmt::format("range_uT={}: LO,HI in µT with LO < HI", echo(value)));
      spec.plausibility.min_uT = lo;
      spec.plausibility.max_uT = hi;
    } else if (!sim && key == "unit") {
      if (value == "nT")
        spec.format.uT_per_unit = 1e-3;
      else if (value == "uT" || value == "µT")
        spec.format.uT_per_unit = 1.0;
      else
        bad(text, fmt::format("unit={}: nT or uT", echo(value)));
    } else if (!sim && key == "pattern") {
      ScalarLineFormat probe;
      probe.pattern = value;
      try {
        (void)ScalarLineParser(probe);
      } catch (const InputError& e) {
        bad(text, e.what());
      }
      spec.format.pattern = value;
    } else {
      bad(text, fmt::format("unknown item {} (keys: {})", echo(key),
                            sim ? "noise_nT, seed"
                                : "baud, column, pattern, unit, sigma_nT, timeout_s, quality_column, min_quality, "
                                  "window_s, range_uT, max_line_bytes"));
    }
  }
  if (spec.format.pattern && spec.format.quality_column)
    bad(text, "quality_column goes with column, not with pattern");
  return spec;
}

SerialScalarReference::SerialScalarReference(const ScalarReferenceSpec& spec)
    : reader_(spec.serial),
      parser_(spec.format),
      plausibility_(spec.plausibility),
      sigma_uT_(spec.sigma_uT),
      text_(spec.text) {
  thread_ = std::thread([this] { receive(); });
}

SerialScalarReference::~SerialScalarReference() {
  quit_ = true;  // the thread looks at it every 50 ms at most
  thread_.join();
}

std::string SerialScalarReference::name() const { return fmt::format("scalar reference {}", text_); }

void SerialScalarReference::receive() {
  std::optional<Clock::time_point> previous_reading;
  try {
    while (!quit_) {
      auto got = reader_.next_line(0.2, [this] { return quit_.load(); });
      if (!got) continue;
      Line line{{}, parser_.parse(got->text), got->end, previous_reading};
      line.text = std::move(got->text);
      if (line.parsed.value_uT) previous_reading = line.end;
      const std::lock_guard lock(mutex_);
      lines_.push_back(std::move(line));
      if (lines_.size() > kMaxQueued) lines_.pop_front();
      arrived_.notify_all();
    }
  } catch (const std::exception& e) {
    const std::lock_guard lock(mutex_);
    error_ = e.what();
    arrived_.notify_all();
  }
}

void SerialScalarReference::discard_pending() {
  const std::lock_guard lock(mutex_);
  since_ = Clock::now();
  lines_.clear();
}

double SerialScalarReference::check(const Line& line, double v) const {
  const std::string& device = reader_.settings().device;
  const char* unit = parser_.format().uT_per_unit == 1.0 ? "uT" : "nT";
  if (expected_uT_ && *expected_uT_ > 0) {
    const double f = plausibility_.max_factor_from_expected, m = *expected_uT_;
    if (v > f * m || v < m / f) {
      const bool unit_off = (v * 1e3 <= f * m && v * 1e3 >= m / f) || (v * 1e-3 <= f * m && v * 1e-3 >= m / f);
      throw HardwareError(fmt::format(
          "{}: reading {:g} µT in line {} is more than a factor {:g} from the {:.3f} µT the configured cage "
          "predicts: {}",
          device, v, echo(line.text), f, m,
          unit_off ? fmt::format("the instrument sends {} but the spec says unit={} (a factor 1000)",
                                 std::string(unit) == "nT" ? "uT" : "nT", unit)
                   : std::string("the wrong column, or not a field reading?")));
    }
  }
  if (!(v >= plausibility_.min_uT && v <= plausibility_.max_uT))
    throw HardwareError(fmt::format(
        "{}: reading {:g} µT in line {} is outside range_uT={:g},{:g} (no lock, or the wrong column or unit?)",
        device, v, echo(line.text), plausibility_.min_uT, plausibility_.max_uT));
  return v;
}

double SerialScalarReference::read_magnitude_uT() {
  const SerialLineSettings& settings = reader_.settings();
  const ScalarLineFormat& format = parser_.format();
  const auto timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(settings.timeout_s));
  int unusable = 0;
  std::string last;
  std::unique_lock lock(mutex_);
  for (;;) {
    const auto deadline = Clock::now() + timeout;
    while (lines_.empty() && !error_) {
      if (stop_signal::requested()) {
        lock.unlock();
        stop_signal::throw_if_requested();
      }
      const auto now = Clock::now();
      if (now >= deadline)
        throw HardwareError(
            fmt::format("{}: no complete line within {} s at {} baud (instrument off, cable, or baud rate?)",
                        settings.device, settings.timeout_s, settings.baud));
      arrived_.wait_for(lock, std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(50)));
    }
    if (lines_.empty()) throw HardwareError(*error_);
    Line line = std::move(lines_.front());
    lines_.pop_front();
    if (since_ && line.end < *since_) continue;  // sent before the dwell began
    last = line.text;
    const bool quality_ok =
        !format.quality_column || (line.parsed.quality && *line.parsed.quality >= format.min_quality);
    if (!line.parsed.value_uT || !quality_ok) {
      if (++unusable > kMaxUnusable)
        throw HardwareError(fmt::format(
            "{}: {} lines without a reading in {}{} (last: {})", settings.device, unusable, parser_.describe(),
            format.quality_column ? fmt::format(" with quality (column {}) at least min_quality={:g}",
                                                *format.quality_column, format.min_quality)
                                  : "",
            echo(last)));
      continue;
    }
    if (since_) {
      // Its count window ends at most when its line ends, and is window_s long, or as long as the time since
      // the instrument's previous reading: it must have begun inside the dwell.
      const double window_s = plausibility_.window_s      ? *plausibility_.window_s
                              : line.previous_reading_end ? seconds(line.end - *line.previous_reading_end)
                                                          : std::numeric_limits<double>::infinity();
      if (seconds(line.end - *since_) < window_s) continue;
    }
    return check(line, *line.parsed.value_uT);
  }
}

SimulatedScalarReference::SimulatedScalarReference(std::function<Eigen::Vector3d()> true_field_uT, double noise_uT,
                                                   std::uint64_t seed)
    : true_field_uT_(std::move(true_field_uT)), noise_uT_(noise_uT), rng_(seed) {}

std::string SimulatedScalarReference::name() const {
  return fmt::format("simulated scalar reference (noise {:.3g} nT)", noise_uT_ * 1e3);
}

double SimulatedScalarReference::read_magnitude_uT() { return true_field_uT_().norm() + noise_uT_ * gauss_(rng_); }

std::unique_ptr<ScalarReference> make_scalar_reference(const ScalarReferenceSpec& spec,
                                                       const std::function<Eigen::Vector3d()>& true_field_uT) {
  if (spec.kind == ScalarReferenceSpec::Kind::serial) return std::make_unique<SerialScalarReference>(spec);
  if (!true_field_uT) throw InputError(fmt::format("scalar reference {}: only in simulation", echo(spec.text, 200)));
  return std::make_unique<SimulatedScalarReference>(true_field_uT, spec.sigma_uT, spec.seed);
}

}  // namespace hh::sensors

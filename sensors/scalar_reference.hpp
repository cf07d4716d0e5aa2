// SPDX-License-Identifier: MIT
#pragma once
// A scalar (total-field) reference magnetometer — Overhauser, proton precession, optically pumped — in the
// cage: the one independent check of the cage's coil constants and orthogonality (|B| does not depend on the
// cage's model). Real ones print one reading per line on a serial port; the simulated one reads a true-field
// callback. Connection specs (docs/cage-uncertainty.md):
//   serial:/dev/ttyUSB1?baud=9600&column=2&unit=nT&sigma_nT=0.1&timeout_s=3&quality_column=3&min_quality=50
//   serial:/dev/ttyUSB1?unit=nT&pattern=F=\s*([0-9.]+)      (pattern last: it may contain '&'; RE2 syntax)
//   sim?noise_nT=0.01&seed=7
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include <Eigen/Core>

#include "sensors/scalar_line_format.hpp"
#include "sensors/serial_line_reader.hpp"

namespace hh::sensors {

class ScalarReference {
 public:
  virtual ~ScalarReference() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  // One reading of |B| (µT). hh::HardwareError when the instrument fails or talks nonsense; hh::StopRequested
  // when a stop is requested while it waits.
  [[nodiscard]] virtual double read_magnitude_uT() = 0;
  // The stated standard uncertainty of one reading (µT, 1σ).
  [[nodiscard]] virtual double stated_sigma_uT() const = 0;
  // From now on only readings taken after now count (the instrument kept talking while the field changed).
  virtual void discard_pending() {}
  // The |B| the configured cage predicts for the readings to come (µT), against which a reading is checked for
  // plausibility (a wrong unit, a column that is not the field); std::nullopt: not known.
  virtual void expect_magnitude_uT(std::optional<double> /*magnitude_uT*/) {}
};

// Plausibility of a serial instrument's readings (docs/cage-uncertainty.md, "Connection specs").
struct ScalarPlausibility {
  double min_uT = 1;     // range_uT: a reading outside [min, max] is refused
  double max_uT = 1000;  //   (99 999 999 nT, 1e300 nT, a negative or zero figure)
  // A reading more than this factor from the expected |B| is refused as a wrong unit (µT read as nT is a
  // factor 1000) or a column that is not the field.
  double max_factor_from_expected = 10;
  // window_s: a reading counts only when its count window — this long, ending when its line ends — began after
  // discard_pending(); std::nullopt: the window is the time since the instrument's previous reading.
  std::optional<double> window_s;
};

struct ScalarReferenceSpec {
  enum class Kind { serial, sim } kind = Kind::serial;
  SerialLineSettings serial;
  ScalarLineFormat format;
  ScalarPlausibility plausibility;
  double sigma_uT = 1e-4;  // serial: sigma_nT (default 0.1 nT); sim: noise_nT (default 0.01 nT)
  std::uint64_t seed = 1;  // sim only
  std::string text;        // as given
};
// hh::InputError naming the spec and the item at fault (unknown key, bad number, unit, pattern).
[[nodiscard]] ScalarReferenceSpec parse_scalar_reference_spec(const std::string& text);

// The instrument on its serial line, read by a thread of its own as its lines arrive, so that every reading
// carries the moment it ended (the harness reads the reference after a dwell, when the lines have waited in
// the driver) and the instrument's rate is known from its own lines.
class SerialScalarReference final : public ScalarReference {
 public:
  explicit SerialScalarReference(const ScalarReferenceSpec& spec);
  ~SerialScalarReference() override;
  SerialScalarReference(const SerialScalarReference&) = delete;
  SerialScalarReference& operator=(const SerialScalarReference&) = delete;
  [[nodiscard]] std::string name() const override;
  [[nodiscard]] double read_magnitude_uT() override;
  [[nodiscard]] double stated_sigma_uT() const override { return sigma_uT_; }
  void discard_pending() override;
  void expect_magnitude_uT(std::optional<double> magnitude_uT) override { expected_uT_ = magnitude_uT; }

 private:
  struct Line {
    std::string text;
    ScalarLine parsed;
    std::chrono::steady_clock::time_point end;
    // When the instrument's previous reading (a line with a number) ended; none before the first.
    std::optional<std::chrono::steady_clock::time_point> previous_reading_end;
  };
  void receive();  // the thread
  [[nodiscard]] double check(const Line& line, double value_uT) const;

  SerialLineReader reader_;
  ScalarLineParser parser_;
  ScalarPlausibility plausibility_;
  double sigma_uT_;
  std::string text_;
  std::optional<double> expected_uT_;

  std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<Line> lines_;            // received, not yet read (bounded: the oldest go first)
  std::optional<std::string> error_;  // what ended the thread (a hang-up, an overlong line)
  std::optional<std::chrono::steady_clock::time_point> since_;  // discard_pending(): readings must begin after it
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

// |B_true| plus white noise of the stated σ. The callback gives the true field (µT) at the moment of the
// reading (it may advance a simulated clock).
class SimulatedScalarReference final : public ScalarReference {
 public:
  SimulatedScalarReference(std::function<Eigen::Vector3d()> true_field_uT, double noise_uT, std::uint64_t seed);
  [[nodiscard]] std::string name() const override;
  [[nodiscard]] double read_magnitude_uT() override;
  [[nodiscard]] double stated_sigma_uT() const override { return noise_uT_; }

 private:
  std::function<Eigen::Vector3d()> true_field_uT_;
  double noise_uT_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

// A serial or simulated reference from a spec; `true_field_uT` is required for sim.
[[nodiscard]] std::unique_ptr<ScalarReference> make_scalar_reference(
    const ScalarReferenceSpec& spec, const std::function<Eigen::Vector3d()>& true_field_uT = {});

}  // namespace hh::sensors

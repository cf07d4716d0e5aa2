// SPDX-License-Identifier: MIT
#pragma once
// A scalar (total-field) reference magnetometer — Overhauser, proton precession, optically pumped — in the
// cage: the one independent check of the cage's coil constants and orthogonality (|B| does not depend on the
// cage's model). Real ones print one reading per line on a serial port; the simulated one reads a true-field
// callback. Connection specs (docs/cage-uncertainty.md):
//   serial:/dev/ttyUSB1?baud=9600&column=2&unit=nT&sigma_nT=0.1&timeout_s=3
//   serial:/dev/ttyUSB1?unit=nT&pattern=F=\s*([0-9.]+)      (pattern last: it may contain '&')
//   sim?noise_nT=0.01&seed=7
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <regex>
#include <string>

#include <Eigen/Core>

#include "sensors/serial_line_reader.hpp"

namespace hh::sensors {

class ScalarReference {
 public:
  virtual ~ScalarReference() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  // One reading of |B| (µT). hh::HardwareError when the instrument fails or talks nonsense.
  [[nodiscard]] virtual double read_magnitude_uT() = 0;
  // The stated standard uncertainty of one reading (µT, 1σ).
  [[nodiscard]] virtual double stated_sigma_uT() const = 0;
  // Drops readings taken before now (the instrument kept talking while the field changed).
  virtual void discard_pending() {}
};

// Where a reading sits in an instrument's line: a 1-based column (fields split at blanks, commas or
// semicolons), or a regular expression (ECMAScript) whose first group is the number.
struct ScalarLineFormat {
  int column = 1;
  std::optional<std::string> pattern;
  double uT_per_unit = 1e-3;  // unit nT (the instruments' usual), or 1 for µT
};
// The reading of one line in µT; std::nullopt when the line holds none (a header or status line).
[[nodiscard]] std::optional<double> parse_scalar_line(const ScalarLineFormat& format, const std::regex* pattern,
                                                      const std::string& line);

struct ScalarReferenceSpec {
  enum class Kind { serial, sim } kind = Kind::serial;
  SerialLineSettings serial;
  ScalarLineFormat format;
  double sigma_uT = 1e-4;  // serial: sigma_nT (default 0.1 nT); sim: noise_nT (default 0.01 nT)
  std::uint64_t seed = 1;  // sim only
  std::string text;        // as given
};
// hh::InputError naming the spec and the item at fault (unknown key, bad number, unit, pattern).
[[nodiscard]] ScalarReferenceSpec parse_scalar_reference_spec(const std::string& text);

class SerialScalarReference final : public ScalarReference {
 public:
  explicit SerialScalarReference(const ScalarReferenceSpec& spec);
  [[nodiscard]] std::string name() const override;
  [[nodiscard]] double read_magnitude_uT() override;
  [[nodiscard]] double stated_sigma_uT() const override { return sigma_uT_; }
  void discard_pending() override { reader_.discard_pending(); }

 private:
  SerialLineReader reader_;
  ScalarLineFormat format_;
  std::optional<std::regex> pattern_;
  double sigma_uT_;
  std::string text_;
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

// SPDX-License-Identifier: MIT
#include "sensors/scalar_reference.hpp"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::sensors {
namespace {

std::optional<double> whole_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  try {
    std::size_t used = 0;
    const double x = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(x)) return std::nullopt;
    return x;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

[[noreturn]] void bad(const std::string& spec, const std::string& message) {
  throw InputError(fmt::format("scalar reference '{}': {}", spec, message));
}

double number_item(const std::string& spec, const std::string& key, const std::string& value, double lo, double hi) {
  const auto x = whole_number(value);
  if (!x || *x < lo || *x > hi) bad(spec, fmt::format("{}={}: must be a number in [{}, {}]", key, value, lo, hi));
  return *x;
}

}  // namespace

std::optional<double> parse_scalar_line(const ScalarLineFormat& format, const std::regex* pattern,
                                        const std::string& line) {
  std::optional<double> value;
  if (pattern) {
    std::smatch m;
    if (std::regex_search(line, m, *pattern) && m.size() > 1) value = whole_number(m[1].str());
  } else {
    std::vector<std::string> fields;
    std::string field;
    for (const char c : line + " ") {
      if (c == ' ' || c == '\t' || c == ',' || c == ';') {
        if (!field.empty()) fields.push_back(field);
        field.clear();
      } else {
        field += c;
      }
    }
    if (format.column >= 1 && static_cast<std::size_t>(format.column) <= fields.size())
      value = whole_number(fields[static_cast<std::size_t>(format.column - 1)]);
  }
  if (!value) return std::nullopt;
  return *value * format.uT_per_unit;
}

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
        "must be serial:DEVICE[?baud=9600&column=N&unit=nT&sigma_nT=0.1&timeout_s=3&pattern=REGEX] or "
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
    if (eq == std::string::npos) bad(text, fmt::format("item '{}' must be KEY=VALUE", item));
    const std::string key = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    if (sim && key == "noise_nT") {
      spec.sigma_uT = number_item(text, key, value, 1e-6, 1e4) * 1e-3;
    } else if (sim && key == "seed") {
      spec.seed = static_cast<std::uint64_t>(number_item(text, key, value, 0, 9.0e15));
    } else if (!sim && key == "baud") {
      const double baud = number_item(text, key, value, 1, 1e7);
      try {
        (void)serial_speed(static_cast<int>(baud));
      } catch (const InputError& e) {
        bad(text, e.what());
      }
      spec.serial.baud = static_cast<int>(baud);
    } else if (!sim && key == "timeout_s") {
      spec.serial.timeout_s = number_item(text, key, value, 0.01, 3600);
    } else if (!sim && key == "sigma_nT") {
      spec.sigma_uT = number_item(text, key, value, 1e-6, 1e4) * 1e-3;
    } else if (!sim && key == "column") {
      const double column = number_item(text, key, value, 1, 1000);
      if (column != std::floor(column)) bad(text, fmt::format("column={}: a whole number from 1", value));
      spec.format.column = static_cast<int>(column);
    } else if (!sim && key == "unit") {
      if (value == "nT")
        spec.format.uT_per_unit = 1e-3;
      else if (value == "uT" || value == "µT")
        spec.format.uT_per_unit = 1.0;
      else
        bad(text, fmt::format("unit={}: nT or uT", value));
    } else if (!sim && key == "pattern") {
      try {
        const std::regex r(value);
        if (r.mark_count() < 1) bad(text, fmt::format("pattern={}: needs a group ( ) around the number", value));
      } catch (const std::regex_error& e) {
        bad(text, fmt::format("pattern={}: not a regular expression ({})", value, e.what()));
      }
      spec.format.pattern = value;
    } else {
      bad(text, fmt::format("unknown item '{}' (keys: {})", key,
                            sim ? "noise_nT, seed" : "baud, column, pattern, unit, sigma_nT, timeout_s"));
    }
  }
  return spec;
}

SerialScalarReference::SerialScalarReference(const ScalarReferenceSpec& spec)
    : reader_(spec.serial), format_(spec.format), sigma_uT_(spec.sigma_uT), text_(spec.text) {
  if (format_.pattern) pattern_.emplace(*format_.pattern);
}

std::string SerialScalarReference::name() const { return fmt::format("scalar reference {}", text_); }

double SerialScalarReference::read_magnitude_uT() {
  constexpr int max_skipped = 5;  // a header or status line now and then, not a stream of them
  std::string line;
  for (int skipped = 0; skipped <= max_skipped; ++skipped) {
    line = reader_.read_line();
    const auto value = parse_scalar_line(format_, pattern_ ? &*pattern_ : nullptr, line);
    if (!value) continue;
    if (!(*value > 0))
      throw HardwareError(
          fmt::format("{}: reading {} µT in line '{}' is not a field magnitude (no lock, or "
                      "the wrong column?)",
                      reader_.settings().device, *value, line));
    return *value;
  }
  throw HardwareError(
      fmt::format("{}: {} lines without a reading in {} (last: '{}')", reader_.settings().device, max_skipped + 1,
                  format_.pattern ? "pattern " + *format_.pattern : fmt::format("column {}", format_.column), line));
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
  if (!true_field_uT) throw InputError(fmt::format("scalar reference '{}': only in simulation", spec.text));
  return std::make_unique<SimulatedScalarReference>(true_field_uT, spec.sigma_uT, spec.seed);
}

}  // namespace hh::sensors

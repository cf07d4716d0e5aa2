// SPDX-License-Identifier: MIT
#include "metrology/currents.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hh::metrology {
namespace {

constexpr const char* kAxis[] = {"x", "y", "z"};

void check(double v, const char* what, int axis) {
  if (!(std::isfinite(v) && v >= 0))
    throw std::invalid_argument(std::string("supply axis ") + kAxis[axis] + ": " + what +
                                " must be finite and >= 0, got " + std::to_string(v));
}

std::string milliamps(double a) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g mA", a * 1e3);
  return buf;
}

}  // namespace

double observed_step_A(const std::vector<double>& values) {
  std::vector<double> distinct;
  for (const double v : values)
    if (std::isfinite(v) && std::find(distinct.begin(), distinct.end(), v) == distinct.end()) {
      distinct.push_back(v);
      if (distinct.size() > 1) break;
    }
  if (distinct.size() < 2) return 0;
  for (double decade = 1e-2; decade > 5e-8; decade /= 10)
    for (const double m : {1.0, 0.5, 0.2}) {
      const double q = m * decade;
      const bool on_grid = std::all_of(values.begin(), values.end(), [q](double v) {
        return !std::isfinite(v) || std::abs(v / q - std::round(v / q)) <= 1e-6;
      });
      if (on_grid) return q;
    }
  return 0;
}

double sigma_of_bound(double bound) {
  if (!(std::isfinite(bound) && bound >= 0))
    throw std::invalid_argument("an accuracy bound must be finite and >= 0, got " + std::to_string(bound));
  return bound / std::sqrt(3.0);
}

CurrentChoice choose_currents(const std::array<SupplyAxis, 3>& axes) {
  CurrentChoice c;
  for (int a = 0; a < 3; ++a) {
    const SupplyAxis& s = axes[static_cast<std::size_t>(a)];
    check(s.setpoint_step_A, "setpoint_step_A", a);
    check(s.readback_step_A, "readback_step_A", a);
    check(s.setpoint_gain_sigma, "setpoint_gain_sigma", a);
    check(s.setpoint_offset_sigma_A, "setpoint_offset_sigma_A", a);
    check(s.readback_gain_sigma, "readback_gain_sigma", a);
    check(s.readback_offset_sigma_A, "readback_offset_sigma_A", a);
    check(s.setpoint_polarity_offset_sigma_A, "setpoint_polarity_offset_sigma_A", a);
    const bool finer =
        s.has_readback && s.readback_step_A > 0 && (s.setpoint_step_A == 0 || s.readback_step_A < s.setpoint_step_A);
    c.use_readback[static_cast<std::size_t>(a)] = finer;
    const double step = finer ? s.readback_step_A : s.setpoint_step_A;
    c.resolution_sigma_A[a] = step / std::sqrt(12.0);
    c.gain_sigma[a] = finer ? s.readback_gain_sigma : s.setpoint_gain_sigma;
    c.offset_sigma_A[a] = finer ? s.readback_offset_sigma_A : s.setpoint_offset_sigma_A;
    c.polarity_offset_sigma_A[a] = finer ? 0.0 : s.setpoint_polarity_offset_sigma_A;
    if (!c.explanation.empty()) c.explanation += " ";
    c.explanation +=
        std::string(kAxis[a]) + ": " +
        (finer ? "read-back current (step " + milliamps(s.readback_step_A) + ", set point " +
                     (s.setpoint_step_A > 0 ? milliamps(s.setpoint_step_A) : std::string("unknown")) + ")."
               : "set-point current (step " +
                     (s.setpoint_step_A > 0 ? milliamps(s.setpoint_step_A) : std::string("unknown")) +
                     (s.has_readback ? "; the read-back does not resolve finer)." : "; no read-back)."));
  }
  return c;
}

Samples select_currents(const Samples& setpoint_A, const Samples& readback_A, const CurrentChoice& choice) {
  Samples out = setpoint_A;
  for (int a = 0; a < 3; ++a) {
    if (!choice.use_readback[static_cast<std::size_t>(a)]) continue;
    if (readback_A.cols() != setpoint_A.cols())
      throw std::invalid_argument("read-back currents: " + std::to_string(readback_A.cols()) + " set points, " +
                                  std::to_string(setpoint_A.cols()) + " set-point currents");
    for (Eigen::Index i = 0; i < setpoint_A.cols(); ++i) {
      if (!std::isfinite(readback_A(a, i)))
        throw std::invalid_argument("read-back current of set point " + std::to_string(i) + ", axis " + kAxis[a] +
                                    " is missing or not finite");
      out(a, i) = readback_A(a, i);
    }
  }
  return out;
}

}  // namespace hh::metrology

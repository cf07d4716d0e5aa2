// SPDX-License-Identifier: MIT
#include "scenarios/earth_rotation.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::scenarios {
namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kArcsecond = std::numbers::pi / (180.0 * 3600.0);
constexpr double kMaxPolarMotion_arcsec = 1.0;
}  // namespace

double gmst_iau82_rad(double ut1_days_since_j2000) {
  // Seconds of time, T in Julian centuries of UT1 from J2000; 240 s of time per degree.
  const double t = ut1_days_since_j2000 / 36525.0;
  const double seconds =
      -6.2e-6 * t * t * t + 0.093104 * t * t + (876600.0 * 3600 + 8640184.812866) * t + 67310.54841;
  const double r = std::fmod(seconds * (std::numbers::pi / 180.0) / 240.0, kTwoPi);
  return r < 0 ? r + kTwoPi : r;
}

double gmst_rad(std::chrono::system_clock::time_point utc) {
  using namespace std::chrono;
  const sys_time<nanoseconds> j2000 = sys_days{year{2000} / January / 1} + hours{12};
  const duration<double, std::ratio<86400>> days = utc - j2000;
  return gmst_iau82_rad(days.count());
}

void validate(const PolarMotion& p) {
  for (const double v : {p.xp_arcsec, p.yp_arcsec})
    if (!std::isfinite(v) || std::abs(v) > kMaxPolarMotion_arcsec)
      throw InputError(
          fmt::format("polar motion {}″, {}″: each component must be within ±{}″ (IERS Bulletin A "
                      "gives xp and yp in arcseconds, about 0.1″ to 0.5″)",
                      p.xp_arcsec, p.yp_arcsec, kMaxPolarMotion_arcsec));
}

Eigen::Matrix3d ecef_from_teme(std::chrono::system_clock::time_point utc, const PolarMotion& polar) {
  const double theta = gmst_rad(utc);
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d pef_from_teme;  // R3(θ)
  pef_from_teme << c, s, 0, -s, c, 0, 0, 0, 1;
  if (polar.xp_arcsec == 0 && polar.yp_arcsec == 0) return pef_from_teme;
  const double xp = polar.xp_arcsec * kArcsecond, yp = polar.yp_arcsec * kArcsecond;
  const double cx = std::cos(xp), sx = std::sin(xp), cy = std::cos(yp), sy = std::sin(yp);
  Eigen::Matrix3d w;  // r_PEF = W · r_ECEF
  w << cx, 0, -sx, sx * sy, cy, cx * sy, sx * cy, -sy, cx * cy;
  return w.transpose() * pef_from_teme;
}

}  // namespace hh::scenarios

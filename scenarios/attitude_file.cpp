// SPDX-License-Identifier: MIT
#include "scenarios/attitude_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "common/time_format.hpp"
#include "scenarios/model_time.hpp"

namespace hh::scenarios {
namespace {

constexpr double kNormTolerance = 1e-3;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

}  // namespace

AttitudeHistory AttitudeHistory::read(const std::filesystem::path& file) {
  return parse(read_text_file(file, "attitude file"), file.string());
}

AttitudeHistory AttitudeHistory::parse(std::string_view text, std::string_view file_name) {
  AttitudeHistory h;
  h.file_ = std::string(file_name);
  bool header_seen = false;
  int line_number = 0;
  auto fail = [&](std::string_view message) -> void {
    throw InputError(fmt::format("{}:{}: {}", file_name, line_number, message));
  };
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++line_number;
    const std::string_view line = trim(text.substr(start, end - start));
    start = end + 1;
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> f = split(line);
    if (!header_seen) {
      header_seen = true;
      const bool since_start = f.size() >= 5 && f[0] == "t_s";
      const bool utc = f.size() >= 5 && f[0] == "utc";
      if (!(since_start || utc) || f[1] != "qw" || f[2] != "qx" || f[3] != "qy" || f[4] != "qz")
        fail(
            fmt::format("the header {} must begin t_s,qw,qx,qy,qz or utc,qw,qx,qy,qz (scalar-first body-to-inertial "
                        "quaternions)",
                        echo(line)));
      h.base_ = utc ? TimeBase::utc : TimeBase::since_start;
      continue;
    }
    if (f.size() < 5) fail(fmt::format("{} fields, at least 5 expected (time, qw, qx, qy, qz)", f.size()));
    double t = 0;
    if (h.base_ == TimeBase::utc) {
      std::chrono::system_clock::time_point utc;
      try {
        utc = parse_time(f[0]).utc;
      } catch (const InputError& e) {
        fail(fmt::format("utc: {}", e.what()));
      }
      if (!h.anchor_) h.anchor_ = utc;
      t = std::chrono::duration<double>(utc - *h.anchor_).count();
    }
    double v[5]{};
    for (std::size_t i = h.base_ == TimeBase::utc ? 1 : 0; i < 5; ++i) {
      const std::string_view s = f[i];
      const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v[i]);
      if (s.empty() || ec != std::errc{} || p != s.data() + s.size() || !std::isfinite(v[i]))
        fail(fmt::format("{} {} is not a finite number", i == 0 ? "t_s" : std::string("q") + "wxyz"[i - 1], echo(s)));
    }
    if (h.base_ == TimeBase::since_start) t = v[0];
    if (!h.t_s_.empty() && !(t > h.t_s_.back()))
      fail(fmt::format("time {} s is not after the row before ({} s): rows must be in increasing time", t,
                       h.t_s_.back()));
    const Eigen::Quaterniond q(v[1], v[2], v[3], v[4]);
    if (!(std::abs(q.norm() - 1.0) <= kNormTolerance))
      fail(fmt::format(
          "quaternion [{}, {}, {}, {}] has norm {:.6g}, not 1 (within {}): a unit quaternion w, x, y, z is "
          "required",
          v[1], v[2], v[3], v[4], q.norm(), kNormTolerance));
    h.t_s_.push_back(t);
    h.q_.push_back(q.normalized());
  }
  if (!header_seen) throw InputError(fmt::format("{}: empty: a header t_s,qw,qx,qy,qz and rows expected", file_name));
  if (h.t_s_.size() < 2)
    throw InputError(fmt::format("{}: {} row(s): at least two are needed to span a time", file_name, h.t_s_.size()));
  return h;
}

std::string AttitudeHistory::span_text() const {
  if (base_ == TimeBase::since_start) return fmt::format("t_s {} to {} s", t_s_.front(), t_s_.back());
  const auto last = *anchor_ + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                   std::chrono::duration<double>(t_s_.back()));
  return fmt::format("utc {} to {}", utc_iso8601(*anchor_), utc_iso8601(last));
}

Eigen::Quaterniond AttitudeHistory::at(double t_s, std::chrono::system_clock::time_point start_utc) const {
  // The time in the file's own base: seconds from the start, or from the first row's UTC.
  const double t =
      base_ == TimeBase::since_start ? t_s : std::chrono::duration<double>(start_utc - *anchor_).count() + t_s;
  if (!(t >= t_s_.front() && t <= t_s_.back())) {
    const auto when = start_utc + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                      std::chrono::duration<double>(t_s));
    throw InputError(
        fmt::format("attitude file {}: the orbit's sample at t = {} s ({}) is outside the file's span, "
                    "{}: the attitude is not extrapolated",
                    file_, t_s, utc_iso8601(when), span_text()));
  }
  const auto upper = std::upper_bound(t_s_.begin(), t_s_.end(), t);
  if (upper == t_s_.end()) return q_.back();
  const std::size_t i = static_cast<std::size_t>(upper - t_s_.begin()) - 1;
  const double fraction = (t - t_s_[i]) / (t_s_[i + 1] - t_s_[i]);
  return q_[i].slerp(fraction, q_[i + 1]).normalized();  // Eigen's slerp takes the shorter arc
}

void AttitudeHistory::check_covers(std::chrono::system_clock::time_point start_utc, double duration_s,
                                   double step_s) const {
  (void)at(0.0, start_utc);
  // The last sample: t = k·step ≤ duration (as OrbitSampling counts them). The span is one interval, so past its
  // end the first sample outside is the one after the last that fits.
  const double last = std::floor(duration_s / step_s * (1 + 1e-12)) * step_s;
  const double offset =
      base_ == TimeBase::since_start ? 0.0 : std::chrono::duration<double>(start_utc - *anchor_).count();
  if (offset + last <= t_s_.back()) return;
  const double first_outside = (std::floor((t_s_.back() - offset) / step_s) + 1) * step_s;
  (void)at(std::min(first_outside, last), start_utc);
}

}  // namespace hh::scenarios

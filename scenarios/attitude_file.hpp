// SPDX-License-Identifier: MIT
#pragma once
// An attitude history from a file, as an ADCS simulation writes one, replayed along the orbit
// (`harness orbit --attitude file:PATH`, `attitude = "file:PATH"` in a scenario's orbit table).
//
// CSV, comma-separated; blank lines and lines starting with '#' are skipped. The first other line is the
// header, whose first five columns are one of
//   t_s,qw,qx,qy,qz      t_s: seconds from the orbit's start (--start, or the step's `start`)
//   utc,qw,qx,qy,qz      utc: an ISO 8601 UTC date-time (2025-08-01T00:00:10.5Z)
// further columns (rates, flags) are ignored. Each row: the time, then the unit quaternion (w, x, y, z: scalar
// first) taking body vectors into the inertial frame of the orbit (v_inertial = q · v_body · q*: the ECI of
// date of a Kepler orbit, TEME of a TLE), the convention of `--attitude tumble`'s `--quaternion`. A
// simulation that writes the inertial-to-body quaternion (q_BI, as many ADCS codes do) writes its conjugate here
// (qw, −qx, −qy, −qz); one that puts the scalar last reorders its columns.
//
// Times strictly increasing, at least two rows; each quaternion's norm within 1e-3 of 1 (it is normalised).
// Between rows the attitude is interpolated by slerp along the shorter arc (q and −q are one attitude); a
// time outside the file's span is refused, never extrapolated.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace hh::scenarios {

class AttitudeHistory {
 public:
  enum class TimeBase { since_start, utc };

  // Throws hh::InputError "FILE:LINE: ..." for a malformed header or row, a time not after the one before, a
  // quaternion that is not of unit norm, fewer than two rows.
  [[nodiscard]] static AttitudeHistory read(const std::filesystem::path& file);
  [[nodiscard]] static AttitudeHistory parse(std::string_view text, std::string_view file_name);

  // The body-to-inertial attitude at `t_s` after the orbit's start `start_utc`; throws hh::InputError naming
  // the time and the file's span when it is outside it.
  [[nodiscard]] Eigen::Quaterniond at(double t_s, std::chrono::system_clock::time_point start_utc) const;

  // Throws as at() does, naming the first of the times t = 0, step, ... ≤ duration outside the span.
  void check_covers(std::chrono::system_clock::time_point start_utc, double duration_s, double step_s) const;

  [[nodiscard]] const std::string& file_name() const { return file_; }
  [[nodiscard]] TimeBase time_base() const { return base_; }
  [[nodiscard]] std::size_t rows() const { return t_s_.size(); }
  // The span as the file states it: seconds from the start, or seconds from `anchor_utc()` for a utc file.
  [[nodiscard]] double first_s() const { return t_s_.front(); }
  [[nodiscard]] double last_s() const { return t_s_.back(); }
  [[nodiscard]] std::optional<std::chrono::system_clock::time_point> anchor_utc() const { return anchor_; }
  // "t_s 0 to 600 s" or "utc 2025-08-01T00:00:00.000Z to 2025-08-01T00:10:00.000Z".
  [[nodiscard]] std::string span_text() const;

 private:
  std::string file_;
  TimeBase base_ = TimeBase::since_start;
  std::optional<std::chrono::system_clock::time_point> anchor_;  // the first row's time, for a utc file
  std::vector<double> t_s_;                                      // since the start, or since the anchor
  std::vector<Eigen::Quaterniond> q_;
};

}  // namespace hh::scenarios

// SPDX-License-Identifier: MIT
#pragma once
// Turns what the runner reports (runner::RunObserver, on the runner's thread) into the live view's events:
// the plan, progress and ETA, each committed set point (commanded field, every sensor's dwell mean, a few raw
// samples for the sphere, the supplies' read-backs with CV/CC), the running vector fit's residual per sensor,
// warnings, pause holds, the coils' state at the end, and the run's final status.
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "live/live_feed.hpp"
#include "runner/campaign_runner.hpp"

namespace hh::live {

// A running fit needs this many fit set points (of clean samples) before it reports a residual: the vector
// model has 12 parameters, and fewer points than twice that say more about the noise than about the fit.
inline constexpr int min_fit_points = 24;
// Raw samples per sensor and set point sent to the sphere view (the dwell mean is always sent).
inline constexpr int sphere_samples_per_setpoint = 12;

class LivePublisher {
 public:
  explicit LivePublisher(LiveFeed& feed) : feed_(feed) {}
  // The observer callbacks to put in runner::RunRequest::observer (they keep a reference to this object);
  // `inner` callbacks, when given, are called too.
  [[nodiscard]] runner::RunObserver observer(const runner::RunObserver& inner = {});
  // After run_campaign returned: the final status (sticky) and the end of the feed.
  void finished(const runner::RunOutcome& outcome);
  // A failure that left run_campaign by an exception (the coils are de-energised by the rig's teardown).
  void failed(const std::string& message);

 private:
  void on_started(const scenarios::Scenario& scenario, int first, runner::Rig& rig);
  void on_setpoint(const runner::CommittedSetpoint& c);
  void on_progress(int committed, const char* state);
  void on_warning(const std::string& message);
  void on_hold(bool holding, int committed, runner::Rig& rig);
  void on_teardown(runner::Rig& rig);
  void fit_sensor(const std::string& sensor);
  [[nodiscard]] double elapsed_s() const;

  struct FitPoints {
    std::vector<Eigen::Vector3d> measured, commanded;
  };
  LiveFeed& feed_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::vector<double> durations_s_;  // settle + dwell per planned set point
  int first_ = 0, planned_ = 0, committed_ = 0;
  double requested_done_s_ = 0;  // Σ(settle + dwell) committed in this session
  std::map<std::string, FitPoints> fit_points_;
};

}  // namespace hh::live

// SPDX-License-Identifier: MIT
#pragma once
// A run of samples from one magnetometer (`harness sensors read`): paced at a rate, or as fast as the chip and
// the bus allow, each sample passed on as good or flagged. A stuck chip repeats bit for bit for a while before
// the driver flags it frozen, so good samples are held back while they repeat: when the run turns out frozen,
// the held ones are passed on as frozen too.
#include <functional>
#include <string>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "sensors/magnetometer.hpp"

namespace hh::sensors {

struct SampleReadPlan {
  int samples = 100;
  double rate_hz = 0;  // 0: as fast as possible
};

struct SampleReadSummary {
  int samples = 0;
  int good = 0;
  int saturated = 0;
  int frozen = 0;
  double span_s = 0;                                   // from the first sample's time to the last's
  Eigen::Vector3d mean_uT = Eigen::Vector3d::Zero();   // over the good samples
  Eigen::Vector3d sigma_uT = Eigen::Vector3d::Zero();  // their standard deviation per axis
  [[nodiscard]] int flagged() const { return saturated + frozen; }
  // (samples − 1) / span, or 0 when there is no span.
  [[nodiscard]] double achieved_rate_hz() const;
};

// `t_s` is the sample's time from the start of the read; `flag` is empty for a good sample, else why it is
// flagged ("frozen", or the flags' text such as "saturated").
using SampleSink = std::function<void(const Sample& sample, double t_s, const std::string& flag)>;

// Reads `plan.samples` samples (the driver initialised), passing each to `sink` in order of their times except
// that a run of bit-identical good samples waits until it is known not to be frozen. Driver errors propagate.
[[nodiscard]] SampleReadSummary read_samples(Magnetometer& sensor, Clock& clock, const SampleReadPlan& plan,
                                             const SampleSink& sink);

}  // namespace hh::sensors

// SPDX-License-Identifier: MIT
#include "sensors/sample_reader.hpp"

#include <cmath>
#include <vector>

namespace hh::sensors {

double SampleReadSummary::achieved_rate_hz() const {
  return samples > 1 && span_s > 0 ? (samples - 1) / span_s : 0.0;
}

SampleReadSummary read_samples(Magnetometer& sensor, Clock& clock, const SampleReadPlan& plan,
                               const SampleSink& sink) {
  SampleReadSummary summary;
  summary.samples = plan.samples;
  const double t0 = clock.now_s();
  std::vector<Sample> held;  // the current run of bit-identical samples: frozen if it grows too long
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  double first_t = 0, last_t = 0;
  auto pass_good = [&](const Sample& sample) {
    sink(sample, sample.t_s - t0, "");
    ++summary.good;
    sum += sample.field_uT;
    sum2 += sample.field_uT.cwiseProduct(sample.field_uT);
  };
  auto pass_flagged = [&](const Sample& sample, const std::string& why) {
    sink(sample, sample.t_s - t0, why);
    if (why.find("saturated") != std::string::npos) ++summary.saturated;
    if (why.find("frozen") != std::string::npos) ++summary.frozen;
  };
  auto flush_held = [&] {
    for (const auto& h : held) pass_good(h);
    held.clear();
  };
  for (int i = 0; i < plan.samples; ++i) {
    if (plan.rate_hz > 0) clock.sleep_s(t0 + i / plan.rate_hz - clock.now_s());
    const Sample sample = sensor.read();
    if (i == 0) first_t = sample.t_s;
    last_t = sample.t_s;
    if (sample.identical_run <= 1 || sample.flags.saturated) flush_held();
    if (sample.flags.frozen) {
      for (const auto& h : held) pass_flagged(h, "frozen");
      held.clear();
      pass_flagged(sample, sample.flags.to_string());
    } else if (!sample.flags.good()) {
      pass_flagged(sample, sample.flags.to_string());
    } else {
      held.push_back(sample);
    }
  }
  flush_held();
  summary.span_s = last_t - first_t;
  if (summary.good > 0) {
    summary.mean_uT = sum / summary.good;
    const Eigen::Vector3d var = (sum2 / summary.good - summary.mean_uT.cwiseProduct(summary.mean_uT)).cwiseMax(0.0);
    summary.sigma_uT = var.cwiseSqrt();
  }
  return summary;
}

}  // namespace hh::sensors

#include "synthetic_run.hpp"

#include <cmath>
#include <random>

#include "synthetic.hpp"

namespace hh::test {

using store::SetpointRole;
using store::StepKind;

Truth sensor_truth() {
  Eigen::Matrix3d soft;
  soft << 1.02, 0.01, 0, 0.01, 0.97, 0.005, 0, 0.005, 1.01;
  // A 3 % gain error that only the absolute models (known magnitude, vector) can see.
  return {1.03 * soft * calib::test::rotation(Eigen::Vector3d(1, 1, 0), 3.0), Eigen::Vector3d(4.0, -2.0, 7.5), 0.02};
}

void fill(store::RunStore& s, const Truth& t, const std::string& thresholds) {
  s.set_meta("scenario_name", "unit <test>");
  s.set_meta("status", "complete");
  s.set_meta("thresholds", thresholds);
  store::SimTruth truth;
  store::SensorTruth& chip = truth.sensors.emplace_back();
  chip.name = "rm3100";
  chip.K = t.K;
  chip.b_uT = t.b;
  chip.noise_uT = t.sigma;
  s.set_truth(truth);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, t.sigma);
  const calib::Samples d = calib::test::fibonacci_directions(300);
  const Eigen::Vector3d ambient(20, 3, -40);
  int index = 0;
  auto add = [&](const Eigen::Vector3d& B, StepKind kind, SetpointRole role, std::optional<double> orbit_t) {
    store::SetpointRecord p;
    p.index = index;
    p.step_kind = kind;
    p.role = role;
    p.commanded_uT = {B.x(), B.y(), B.z()};
    p.coils_off = role == SetpointRole::ambient;
    p.orbit_t_s = orbit_t;
    p.t_start_s = 10.0 * index;
    p.t_end_s = p.t_start_s + 1;
    std::vector<store::SampleRecord> samples;
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d raw = t.K * B + t.b + Eigen::Vector3d(g(rng), g(rng), g(rng));
      store::SampleRecord r;
      r.setpoint = index;
      r.sensor = "rm3100";
      r.t_s = p.t_start_s + 0.1 * k;
      r.field_uT = {raw.x(), raw.y(), raw.z()};
      samples.push_back(r);
    }
    s.commit_setpoint(p, samples, {}, {});
    ++index;
  };
  add(ambient, StepKind::ambient_check, SetpointRole::ambient, std::nullopt);
  for (int i = 0; i < 300; ++i)
    add(50.0 * d.col(i), StepKind::sphere_sweep, i % 5 == 0 ? SetpointRole::holdout : SetpointRole::fit,
        std::nullopt);
  add(ambient, StepKind::ambient_check, SetpointRole::ambient, std::nullopt);
  for (int i = 0; i < 20; ++i)
    add(Eigen::Vector3d(30 * std::cos(i * 0.3), 30 * std::sin(i * 0.3), 10), StepKind::orbit_replay,
        SetpointRole::orbit, 60.0 * i);
  add(ambient, StepKind::ambient_check, SetpointRole::ambient, std::nullopt);
}

}  // namespace hh::test

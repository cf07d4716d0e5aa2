// SPDX-License-Identifier: MIT
#include "synthetic_run.hpp"

#include <cmath>
#include <random>

#include <Eigen/LU>
#include <fmt/format.h>

#include "common/ordered_draws.hpp"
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

Eigen::Matrix3d coil_matrix() {
  Eigen::Matrix3d C;
  C << 47.6, 0.35, -0.22, 0.28, 48.9, 0.41, -0.31, 0.19, 50.3;
  return C;
}

std::string cage_text(const std::string& extra) {
  // A whole cage file, as a run records it (the analysis reads it with cage/'s parser): three Riden RD6006
  // with polarity relays behind one gateway, and the coil matrix of coil_matrix().
  std::string axes;
  for (int a = 0; a < 3; ++a)
    axes += fmt::format(
        "[axes.{}]\nconnection = \"tcp:127.0.0.1:1502?unit={}\"\nprofile = \"riden-rd6006\"\npolarity = \"relay\"\n"
        "relay_board = \"bridge\"\nrelay_positive = [{}, {}]\nrelay_negative = [{}, {}]\ncoil_resistance_ohm = 3.2\n",
        "xyz"[a], a + 1, 4 * a, 4 * a + 1, 4 * a + 2, 4 * a + 3);
  return axes +
         "[relay_boards.bridge]\nconnection = \"tcp:127.0.0.1:1502?unit=10\"\n"
         "[limits]\nmax_current_A = 4.0\nmax_voltage_V = 18.0\nmax_slew_A_per_s = 4.0\nmax_field_uT = 150.0\n"
         "compliance_margin_V = 2.0\nsettle_tolerance_A = 0.004\nsettle_hold_s = 0.3\nsettle_timeout_s = 3.0\n"
         "[coil]\nmatrix_uT_per_A = [[47.6, 0.35, -0.22], [0.28, 48.9, 0.41], [-0.31, 0.19, 50.3]]\n"
         "ambient_uT = [20, 3, -40]\n" +
         extra;
}

void fill(store::RunStore& s, const Truth& t, const std::string& thresholds, const SyntheticOptions& options) {
  s.set_meta("scenario_name", "unit <test>");
  if (!options.cage_text.empty()) s.set_meta("cage_text", options.cage_text);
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
  std::uniform_real_distribution<double> u(0, 1);
  const calib::Samples d = calib::test::fibonacci_directions(300);
  const Eigen::Vector3d ambient(20, 3, -40);
  int index = 0;
  auto add = [&](const Eigen::Vector3d& B, StepKind kind, SetpointRole role, std::optional<double> orbit_t) {
    store::SetpointRecord p;
    p.index = index;
    p.step_kind = kind;
    p.role = role;
    p.commanded_uT = B;
    p.coils_off = role == SetpointRole::ambient;
    p.orbit_t_s = orbit_t;
    Eigen::Vector3d B_true = B;
    std::vector<store::ReadbackRecord> readbacks;
    if (role != SetpointRole::ambient) {
      Eigen::Vector3d I = coil_matrix().inverse() * (B - ambient);
      if (options.readback_step_A > 0) {
        I = (I / 1e-3).array().round() * 1e-3;  // the set point's grid
        const Eigen::Vector3d B_set = coil_matrix() * I + ambient;
        p.commanded_uT = B_set;
        Eigen::Vector3d flowing = I;
        for (int a = 0; a < 3; ++a) flowing(a) += 1e-3 * (u(rng) - 0.5);
        B_true = coil_matrix() * flowing + ambient;
        for (int a = 0; a < 3; ++a) {
          store::ReadbackRecord r;
          r.setpoint = index;
          r.axis = hh::kAxes[static_cast<std::size_t>(a)];
          r.t_s = 10.0 * index + 0.5;
          r.set_current_A = I(a);
          r.current_A = std::round(flowing(a) / options.readback_step_A) * options.readback_step_A;
          r.mode = hh::Regulation::cc;
          r.protection = hh::Protection::none;
          r.output_on = true;
          readbacks.push_back(r);
        }
      }
      p.current_A = I;
    }
    p.t_start_s = 10.0 * index;
    p.t_end_s = p.t_start_s + 1;
    std::vector<store::SampleRecord> samples;
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d raw = t.K * B_true + t.b + hh::draw_vector3([&] { return g(rng); });
      store::SampleRecord r;
      r.setpoint = index;
      r.sensor = hh::SensorKind::rm3100;
      r.t_s = p.t_start_s + 0.1 * k;
      r.field_uT = raw;
      samples.push_back(r);
    }
    s.commit_setpoint(p, samples, readbacks, {});
    ++index;
  };
  add(ambient, StepKind::ambient_check, SetpointRole::ambient, std::nullopt);
  for (int i = 0; i < 300; ++i)
    add((options.magnitude ? options.magnitude(d.col(i)) : 50.0) * d.col(i), StepKind::sphere_sweep,
        i % 5 == 0 ? SetpointRole::holdout : SetpointRole::fit, std::nullopt);
  add(ambient, StepKind::ambient_check, SetpointRole::ambient, std::nullopt);
  for (int i = 0; i < 20; ++i)
    add(Eigen::Vector3d(30 * std::cos(i * 0.3), 30 * std::sin(i * 0.3), 10), StepKind::orbit_replay,
        SetpointRole::orbit, 60.0 * i);
  if (options.extra_steps) {
    add(Eigen::Vector3d::Zero(), StepKind::null_field, SetpointRole::check, std::nullopt);
    for (double m : {5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 80.0, 100.0})
      add(m * Eigen::Vector3d::Ones().normalized(), StepKind::magnitude_steps, SetpointRole::check, std::nullopt);
    for (int a = 0; a < 3; ++a)
      for (double m : {-50.0, -25.0, 25.0, 50.0})
        add(m * Eigen::Vector3d::Unit(a), StepKind::axis_sweeps, SetpointRole::check, std::nullopt);
  }
  add(ambient, StepKind::ambient_check, SetpointRole::ambient, std::nullopt);
}

}  // namespace hh::test

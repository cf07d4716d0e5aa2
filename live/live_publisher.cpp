// SPDX-License-Identifier: MIT
#include "live/live_publisher.hpp"

#include <algorithm>
#include <exception>
#include <numeric>

#include <nlohmann/json.hpp>

#include "calib/vector_fit.hpp"
#include "runner/rig.hpp"

namespace hh::live {
namespace {

using nlohmann::json;

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace

runner::RunObserver LivePublisher::observer(const runner::RunObserver& inner) {
  runner::RunObserver o;
  o.started = [this, f = inner.started](const scenarios::Scenario& s, int first, runner::Rig& rig) {
    on_started(s, first, rig);
    if (f) f(s, first, rig);
  };
  o.setpoint_committed = [this, f = inner.setpoint_committed](const runner::CommittedSetpoint& c) {
    on_setpoint(c);
    if (f) f(c);
  };
  o.after_setpoint = [this, f = inner.after_setpoint](int committed, runner::Rig& rig) {
    on_progress(committed, "running");
    if (f) f(committed, rig);
  };
  o.warning = [this, f = inner.warning](const std::string& message) {
    on_warning(message);
    if (f) f(message);
  };
  o.hold = [this, f = inner.hold](bool holding, int committed, runner::Rig& rig) {
    on_hold(holding, committed, rig);
    if (f) f(holding, committed, rig);
  };
  o.before_teardown = [this, f = inner.before_teardown](runner::Rig& rig) {
    on_teardown(rig);
    if (f) f(rig);
  };
  return o;
}

double LivePublisher::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void LivePublisher::on_started(const scenarios::Scenario& scenario, int first, runner::Rig& rig) {
  start_ = std::chrono::steady_clock::now();
  first_ = committed_ = first;
  planned_ = static_cast<int>(scenario.setpoints.size());
  durations_s_.clear();
  for (const auto& p : scenario.setpoints) durations_s_.push_back(p.settle_s + p.dwell_s);
  json sensors = json::array();
  for (const auto& [name, m] : rig.sensors()) sensors.push_back(name);
  feed_.publish("plan",
                dump({{"scenario", scenario.name},
                      {"planned", planned_},
                      {"first", first},
                      {"sensors", sensors},
                      {"simulated", rig.is_simulated()},
                      {"planned_s", scenario.planned_s()},
                      {"min_fit_points", min_fit_points}}),
                true);
  on_progress(first, "running");
}

void LivePublisher::on_progress(int committed, const char* state) {
  committed_ = committed;
  const auto from = durations_s_.begin() + std::clamp(committed, 0, static_cast<int>(durations_s_.size()));
  const double remaining_s = std::accumulate(from, durations_s_.end(), 0.0);
  const double elapsed = elapsed_s();
  // The pace so far (wall seconds per requested second: below 1 in virtual time) scales what is left.
  json eta = nullptr;
  if (requested_done_s_ > 0) eta = remaining_s * elapsed / requested_done_s_;
  feed_.publish("progress", dump({{"done", committed},
                                  {"planned", planned_},
                                  {"first", first_},
                                  {"elapsed_s", elapsed},
                                  {"remaining_requested_s", remaining_s},
                                  {"eta_s", eta},
                                  {"state", state}}));
}

void LivePublisher::on_setpoint(const runner::CommittedSetpoint& c) {
  const auto& rec = c.setpoint;
  if (rec.index >= 0 && rec.index < static_cast<int>(durations_s_.size()))
    requested_done_s_ += durations_s_[static_cast<std::size_t>(rec.index)];
  struct Sum {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0, flagged = 0, kept = 0, seen = 0;
    std::uint32_t flags = 0;
    json samples = json::array();
  };
  std::map<std::string, Sum> per_sensor;
  std::map<std::string, int> totals;
  for (const auto& s : c.samples) ++totals[to_string(s.sensor)];
  for (const auto& s : c.samples) {
    Sum& m = per_sensor[to_string(s.sensor)];
    const Eigen::Vector3d& v = s.field_uT;
    if (s.flags) {
      ++m.flagged;
      m.flags |= s.flags;
    } else {
      m.sum += v;
      ++m.n;
    }
    // Evenly spread raw samples for the sphere (flagged ones too: the view marks them).
    const int total = totals[to_string(s.sensor)];
    const int every = std::max(1, total / sphere_samples_per_setpoint);
    if (m.seen++ % every == 0 && m.kept < sphere_samples_per_setpoint) {
      ++m.kept;
      m.samples.push_back(json::array({v.x(), v.y(), v.z(), s.flags != 0}));
    }
  }
  json sensors = json::object();
  const Eigen::Vector3d& commanded = rec.commanded_uT;
  for (auto& [name, m] : per_sensor) {
    json mean = nullptr;
    if (m.n > 0) {
      const Eigen::Vector3d mu = m.sum / m.n;
      mean = vec(mu);
      if (rec.role == store::SetpointRole::fit && !rec.coils_off && m.flagged == 0) {
        auto& pts = fit_points_[name];
        pts.measured.push_back(mu);
        pts.commanded.push_back(commanded);
      }
    }
    sensors[name] = {
        {"mean_uT", mean}, {"n", m.n}, {"flagged", m.flagged}, {"flags", m.flags}, {"samples", std::move(m.samples)}};
  }
  json supplies = json::array();
  for (const auto& r : c.readbacks)
    supplies.push_back({{"axis", to_string(r.axis)},
                        {"set_current_A", r.set_current_A},
                        {"set_voltage_V", r.set_voltage_V},
                        {"current_A", r.current_A},
                        {"voltage_V", r.voltage_V},
                        {"mode", to_string(r.mode)},
                        {"protection", to_string(r.protection)},
                        {"output_on", r.output_on}});
  feed_.publish("setpoint", dump({{"index", rec.index},
                                  {"step_index", rec.step_index},
                                  {"kind", to_string(rec.step_kind)},
                                  {"role", to_string(rec.role)},
                                  {"coils_off", rec.coils_off},
                                  {"commanded_uT", vec(rec.commanded_uT)},
                                  {"current_A", vec(rec.current_A)},
                                  {"sensors", sensors},
                                  {"supplies", supplies}}));
  for (const auto& [name, m] : per_sensor)
    if (m.flagged > 0)
      feed_.publish("flagged",
                    dump({{"index", rec.index}, {"sensor", name}, {"count", m.flagged}, {"flags", m.flags}}));
  if (rec.role == store::SetpointRole::fit)
    for (const auto& [name, m] : per_sensor) fit_sensor(name);
}

void LivePublisher::fit_sensor(const std::string& sensor) {
  const auto it = fit_points_.find(sensor);
  if (it == fit_points_.end()) return;
  const auto& pts = it->second;
  const auto n = static_cast<int>(pts.measured.size());
  if (n < min_fit_points) return;
  calib::Samples raw(3, n), commanded(3, n);
  for (int i = 0; i < n; ++i) {
    raw.col(i) = pts.measured[static_cast<std::size_t>(i)];
    commanded.col(i) = pts.commanded[static_cast<std::size_t>(i)];
  }
  try {
    const calib::VectorCalibration v = calib::fit_vector(raw, commanded);
    feed_.publish("fit", dump({{"sensor", sensor},
                               {"model", "vector"},
                               {"points", n},
                               {"residual_rms_uT", v.vector_residual_rms_uT},
                               {"rotation_deg", v.rotation_angle_deg}}));
  } catch (const std::exception& e) {  // the points do not span three dimensions yet
    feed_.publish("fit", dump({{"sensor", sensor}, {"model", "vector"}, {"points", n}, {"refused", e.what()}}));
  }
}

void LivePublisher::on_warning(const std::string& message) {
  feed_.publish("warning", dump({{"message", message}, {"elapsed_s", elapsed_s()}}));
}

namespace {
json coils_state(runner::Rig& rig) {
  if (!rig.is_simulated()) return {{"simulated", false}};
  return {{"simulated", true},
          {"currents_A", vec(rig.simulated_coil_currents_A())},
          {"output_on", rig.simulated_output_on()}};
}
}  // namespace

void LivePublisher::on_hold(bool holding, int committed, runner::Rig& rig) {
  feed_.publish("hold", dump({{"holding", holding}, {"committed", committed}, {"coils", coils_state(rig)}}));
  on_progress(committed, holding ? "paused" : "running");
}

void LivePublisher::on_teardown(runner::Rig& rig) {
  feed_.publish("coils", dump({{"final", true}, {"coils", coils_state(rig)}}), true);
}

void LivePublisher::finished(const runner::RunOutcome& o) {
  feed_.publish("status",
                dump({{"status", to_string(o.status())},
                      {"done", o.setpoints_done},
                      {"planned", o.setpoints_planned},
                      {"signal", o.signal},
                      {"stopped_by", o.end == runner::RunEnd::sensor_fault ? o.reason : std::string()},
                      {"failure", o.status() == store::RunStatus::failed ? o.reason : std::string()},
                      {"dir", o.dir.string()},
                      {"elapsed_s", elapsed_s()}}),
                true);
  feed_.close();
}

void LivePublisher::failed(const std::string& message) {
  feed_.publish("status", dump({{"status", "failed"}, {"failure", message}, {"elapsed_s", elapsed_s()}}), true);
  feed_.close();
}

}  // namespace hh::live

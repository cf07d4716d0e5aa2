// SPDX-License-Identifier: MIT
// One set point of a campaign: command → settle → sample every sensor for the dwell → commit.
#include <limits>
#include <map>

#include <fmt/format.h>

#include "common/sample_flags.hpp"
#include "common/stop_signal.hpp"
#include "runner/campaign_session.hpp"
#include "runner/temperature_sampling.hpp"
#include "scenarios/scenario.hpp"
#include "store/vocabulary.hpp"

namespace hh::runner {
namespace {

// The true fields of a simulated dwell: at the cage centre over every chip's instants (true_fields), and per chip
// at its own position and instants (sensor_true_fields).
struct DwellTruth {
  std::vector<Eigen::Vector3d> all;
  std::map<SensorKind, std::vector<Eigen::Vector3d>> seen;
};

// Sample every sensor `n` times over `dwell_s` from now at the scenario's instants (spread over the mains phase:
// scenarios::sample_instants_s), interleaving the chips on their one bus: all start together, each is read as
// soon as it is ready.
std::vector<store::SampleRecord> sample_dwell(Rig& rig, int setpoint, int n, double dwell_s, double mains_Hz,
                                              DwellTruth& truth) {
  std::vector<store::SampleRecord> out;
  Clock& clock = rig.clock();
  const double t0 = clock.now_s();
  const std::vector<double> instants = scenarios::sample_instants_s(n, dwell_s, mains_Hz);
  std::vector<sensors::Magnetometer*> chips;
  for (const auto& [name, m] : rig.sensors()) chips.push_back(m.get());
  for (int k = 0; k < n; ++k) {
    stop_signal::throw_if_requested();
    clock.sleep_s(t0 + instants[static_cast<std::size_t>(k)] - clock.now_s());
    for (auto* m : chips) m->start_measurement();
    std::vector<sensors::Magnetometer*> pending = chips;
    while (!pending.empty()) {
      double next = std::numeric_limits<double>::infinity();
      for (auto it = pending.begin(); it != pending.end();) {
        if ((*it)->data_ready()) {
          const sensors::Sample s = (*it)->read_result();
          store::SampleRecord r;
          r.setpoint = setpoint;
          r.sensor = s.sensor;
          r.t_s = s.t_s;
          for (int a = 0; a < 3; ++a)
            r.raw_counts[static_cast<std::size_t>(a)] = s.raw_counts[static_cast<std::size_t>(a)];
          r.field_uT = v3(s.field_uT);
          r.flags = s.flags.bits();
          out.push_back(r);
          if (rig.is_simulated()) {
            truth.all.push_back(rig.true_field_uT(s.t_s));
            truth.seen[r.sensor].push_back(rig.true_field_uT(s.t_s, r.sensor));
          }
          it = pending.erase(it);
        } else {
          next = std::min(next, (*it)->next_poll_time_s());
          ++it;
        }
      }
      if (!pending.empty()) {
        stop_signal::throw_if_requested();
        clock.sleep_s(next - clock.now_s());
      }
    }
  }
  // The dwell lasts what the scenario asked, even when the bus was quicker.
  clock.sleep_s(t0 + dwell_s - clock.now_s());
  return out;
}

// Live warnings for one set point's samples: flagged samples per sensor, and at an ambient check (coils off) a
// mean that moved more than 1 µT from the sensor's first ambient check. True when a sample was flagged.
bool warn_live(CampaignSession& session, int setpoint, bool coils_off,
               const std::vector<store::SampleRecord>& samples) {
  std::map<std::string, std::pair<std::uint32_t, int>> flagged;  // sensor name -> (flags seen, count)
  std::map<std::string, std::pair<Eigen::Vector3d, int>> sums;
  for (const auto& s : samples) {
    if (s.flags) {
      auto& f = flagged[to_string(s.sensor)];
      f.first |= s.flags;
      ++f.second;
    } else {
      auto& m = sums.try_emplace(to_string(s.sensor), Eigen::Vector3d::Zero(), 0).first->second;
      m.first += Eigen::Vector3d(s.field_uT[0], s.field_uT[1], s.field_uT[2]);
      ++m.second;
    }
  }
  if (session.live_warning) {
    for (const auto& [sensor, f] : flagged)
      session.live_warning(fmt::format("sensor {}: {} of its samples at set point {} flagged {}", sensor, f.second,
                                       setpoint, sample_flag_names(f.first)));
  }
  if (coils_off) {
    for (const auto& [sensor, m] : sums) {
      const Eigen::Vector3d mean = m.first / m.second;
      const auto first = session.first_ambient_uT.try_emplace(sensor, mean).first->second;
      const double moved = (mean - first).norm();
      if (moved > 1.0 && session.live_warning)
        session.live_warning(
            fmt::format("ambient check at set point {}: sensor {} reads {:.2f} µT from its first "
                        "ambient check (the lab field moved, or the sensor drifted)",
                        setpoint, sensor, moved));
    }
  }
  return !flagged.empty();
}

}  // namespace

double run_setpoint(CampaignSession& session, int i) {
  Rig& rig = *session.rig;
  const auto& p = session.plan.scenario.setpoints[static_cast<std::size_t>(i)];
  store::SetpointRecord rec;
  rec.index = i;
  rec.step_index = p.step_index;
  rec.step_kind = p.step_kind;
  rec.role = p.role;
  rec.coils_off = p.coils_off;
  rec.orbit_t_s = p.orbit_t_s;
  const double commanded_at = rig.clock().now_s();
  std::vector<store::ReadbackRecord> readbacks;
  if (p.coils_off) {
    rig.cage().de_energise();
    rec.commanded_uT = v3(session.plan.cage.ambient_uT());
    rec.settle_s = rig.clock().now_s() - commanded_at;
  } else {
    const cage::FieldResult f = rig.cage().apply_field(p.field_uT);
    // Scored against the field the coil model predicts for the currents actually set (the supplies'
    // set-point resolution is known, not an error of the sensor).
    rec.commanded_uT = v3(f.predicted_field_uT);
    rec.current_A = v3(f.currents_A);
    rec.settle_s = f.settle_time_s;
    for (const auto& a : f.axes)
      readbacks.push_back({i, required(parse_axis(a.axis), "the cage", "axis", a.axis), a.readback.time_s,
                           a.current_commanded_A, a.voltage_commanded_V, a.readback.voltage_out_V,
                           a.current_readback_A, a.readback.regulation, a.readback.protection, a.readback.output_on});
  }
  const auto temperature_C = read_board_temperature_C(rig);  // while the cage settles
  // The scenario's settle time counts from the command; the cage's own settling is part of it.
  rig.clock().sleep_s(commanded_at + p.settle_s - rig.clock().now_s());
  rec.utc = now_utc();
  rec.t_start_s = rig.clock().now_s();
  // The reference's readings are those of this dwell: whatever it sent while the field changed is dropped.
  if (session.reference) session.reference->instrument->discard_pending();
  DwellTruth true_fields;
  auto samples = sample_dwell(rig, i, p.samples, p.dwell_s, session.plan.scenario.mains_Hz, true_fields);
  stamp_temperature(samples, temperature_C);
  const bool sensor_fault = warn_live(session, i, p.coils_off, samples);
  rec.t_end_s = rig.clock().now_s();
  auto mean_of = [](const std::vector<Eigen::Vector3d>& v) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& t : v) mean += t / static_cast<double>(v.size());
    return v3(mean);
  };
  std::optional<store::Vec3> truth;
  if (!true_fields.all.empty()) truth = mean_of(true_fields.all);
  std::map<SensorKind, store::Vec3> seen;
  for (const auto& [sensor, fields] : true_fields.seen) seen.emplace(sensor, mean_of(fields));
  // A reference that fails here fails the set point like a sensor would: nothing of it is committed, the run
  // stops safely and a resume repeats it.
  std::optional<store::ReferenceRecord> reference;
  const double commanded_uT = Eigen::Vector3d(rec.commanded_uT[0], rec.commanded_uT[1], rec.commanded_uT[2]).norm();
  if (session.reference && commanded_uT >= session.reference->plan.min_field_uT) {
    session.reference->instrument->expect_magnitude_uT(commanded_uT);  // for its plausibility check
    reference = read_reference(*session.reference, i, rec.t_start_s, rec.t_end_s, rig.clock().now_s());
  }
  std::vector<store::EventRecord> events;
  events.swap(session.pending_events);
  session.store->commit_setpoint(rec, samples, readbacks, events, truth, reference, seen);
  if (session.observer && session.observer->setpoint_committed)
    session.observer->setpoint_committed(CommittedSetpoint{rec, samples, readbacks});
  // The set point is committed (the run resumes after it); the cage is de-energised on the way out.
  if (sensor_fault && session.stop_on_sensor_fault) throw SensorFaultStop(i);
  return rec.t_end_s;
}

}  // namespace hh::runner

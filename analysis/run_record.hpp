// SPDX-License-Identifier: MIT
#pragma once
// Everything a run recorded, loaded from its run store once: what the analysis works on and what the reports
// render (provenance, events, the samples they plot, the CSV tables), so no later layer reads run.sqlite.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "store/records.hpp"
#include "store/run_store.hpp"
#include "store/sim_truth.hpp"
#include "store/vocabulary.hpp"

namespace hh::analysis {

struct RunRecord {
  std::filesystem::path dir;
  std::map<std::string, std::string, std::less<>> meta;             // run_meta (keys: store::meta_key)
  std::vector<store::SetpointRecord> setpoints;                     // in execution order
  std::map<std::string, std::vector<store::SampleRecord>> samples;  // by sensor; by set point, then time
  std::vector<store::ReadbackRecord> readbacks;
  std::vector<store::EventRecord> events;
  std::map<int, store::Vec3> true_fields;  // simulated runs: mean true field of each dwell, by set point
  // Simulated runs: the true field each chip saw (its position, its own instants), by sensor and set point; empty
  // for runs recorded before it (true_field_seen_by falls back to true_fields).
  std::map<std::string, std::map<int, store::Vec3>> sensor_true_fields;
  std::map<int, store::ReferenceRecord> reference;  // the scalar reference's |B|, by set point (when the run had one)
  store::SimTruth truth;                            // simulated runs; empty in the lab

  [[nodiscard]] std::optional<std::string> meta_value(std::string_view key) const;
  // run_meta "mains_hz": the mains frequency the run spread its sample instants over; 0 when the run did not (or
  // was recorded before the key). hh::InputError for text that is not 0, 50 or 60.
  [[nodiscard]] double mains_hz() const;
  // run_meta "status"; std::nullopt when absent. hh::InputError for a status this build does not know.
  [[nodiscard]] std::optional<store::RunStatus> status() const;
  [[nodiscard]] const store::SetpointRecord* setpoint(int index) const;  // nullptr when not committed
  // The true field `sensor` saw during a set point's dwell; nullptr without one.
  [[nodiscard]] const store::Vec3* true_field_seen_by(std::string_view sensor, int setpoint) const;
};

[[nodiscard]] RunRecord load_run(const store::RunStore& store);
// Opens DIR/run.sqlite (hh::InputError when DIR holds no run store) and loads it.
[[nodiscard]] RunRecord load_run(const std::filesystem::path& dir);

}  // namespace hh::analysis

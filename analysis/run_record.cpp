// SPDX-License-Identifier: MIT
#include "analysis/run_record.hpp"

#include <fmt/format.h>

namespace hh::analysis {

std::optional<std::string> RunRecord::meta_value(std::string_view key) const {
  const auto it = meta.find(key);
  return it == meta.end() ? std::nullopt : std::optional<std::string>(it->second);
}

double RunRecord::mains_hz() const {
  const auto text = meta_value(store::meta_key::mains_hz);
  if (!text || text->empty()) return 0;
  for (const double hz : {0.0, 50.0, 60.0})
    if (*text == fmt::format("{}", hz)) return hz;
  throw InputError((dir / "run.sqlite").string() + ": run_meta 'mains_hz': expected 0, 50 or 60, got '" + *text +
                   "'");
}

std::optional<store::RunStatus> RunRecord::status() const {
  const auto text = meta_value(store::meta_key::status);
  if (!text) return std::nullopt;
  return required(parse_run_status(*text), (dir / "run.sqlite").string() + ": run_meta 'status'", "run status",
                  *text);
}

const store::SetpointRecord* RunRecord::setpoint(int index) const {
  // Set points are committed in index order from 0, so the index is the position; checked all the same.
  if (index >= 0 && static_cast<std::size_t>(index) < setpoints.size() &&
      setpoints[static_cast<std::size_t>(index)].index == index)
    return &setpoints[static_cast<std::size_t>(index)];
  for (const auto& p : setpoints)
    if (p.index == index) return &p;
  return nullptr;
}

RunRecord load_run(const store::RunStore& store) {
  RunRecord r;
  r.dir = store.dir();
  for (auto& [key, value] : store.all_meta()) r.meta.emplace(key, value);
  r.setpoints = store.setpoints();
  for (const SensorKind sensor : store.sensors()) r.samples.emplace(to_string(sensor), store.samples(sensor));
  r.readbacks = store.readbacks();
  r.events = store.events();
  r.true_fields = store.true_fields();
  for (auto& [sensor, fields] : store.sensor_true_fields())
    r.sensor_true_fields[to_string(sensor)] = std::move(fields);
  r.reference = store.reference_readings();
  r.truth = store.sim_truth();
  return r;
}

RunRecord load_run(const std::filesystem::path& dir) { return load_run(store::RunStore::open(dir, true)); }

const store::Vec3* RunRecord::true_field_seen_by(std::string_view sensor, int index) const {
  if (const auto per = sensor_true_fields.find(std::string(sensor)); per != sensor_true_fields.end()) {
    const auto it = per->second.find(index);
    return it != per->second.end() ? &it->second : nullptr;
  }
  const auto it = true_fields.find(index);
  return it != true_fields.end() ? &it->second : nullptr;
}

}  // namespace hh::analysis

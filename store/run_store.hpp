// SPDX-License-Identifier: MIT
#pragma once
// DIR/run.sqlite: everything a run measured, written as it goes (WAL; one transaction per set point), so a
// killed run keeps every committed set point and can be resumed and re-analysed. Schema in docs/file-formats.md.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "store/records.hpp"
#include "store/sim_truth.hpp"

namespace hh::store {

class Database;

inline constexpr int kSchemaVersion = 1;

class RunStore {
 public:
  // Creates DIR (if needed) and DIR/run.sqlite; refuses (hh::InputError) when a run.sqlite is already there.
  // `durable`: fsync every commit (synchronous=FULL) — for lab runs, so that a power cut loses nothing
  // committed; simulated runs use synchronous=NORMAL, durable against a killed process.
  static RunStore create(const std::filesystem::path& dir, bool durable);
  // Refuses (hh::InputError) a DIR that `create` would refuse: one that holds a run, or is not empty (its
  // files — another run's results.json, someone's data — would be overwritten or mixed in), or is not a
  // directory. Called before anything is built, so the refusal comes first.
  static void check_new_run_dir(const std::filesystem::path& dir);
  // Opens an existing run; hh::InputError when DIR holds no run store of this schema, StoreDamaged (an
  // InputError) when run.sqlite is truncated or its pages are damaged. `read_only`: for readers (report,
  // export), which then work on a run archived read-only or owned by another user.
  static RunStore open(const std::filesystem::path& dir, bool read_only = false);
  // hh::InputError naming DIR/run.sqlite when it exists but is a directory or another non-regular file.
  static void refuse_non_file_store(const std::filesystem::path& dir);

  RunStore(RunStore&&) noexcept;
  RunStore& operator=(RunStore&&) noexcept;
  ~RunStore();

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }

  // Run metadata (key/value text), each write committed at once.
  void set_meta(std::string_view key, std::string_view value);
  [[nodiscard]] std::optional<std::string> meta(std::string_view key) const;
  [[nodiscard]] std::map<std::string, std::string> all_meta() const;

  // The simulator's ground truth, kept apart from the measurements (table sim_truth), written once per run.
  void set_truth(const SimTruth& truth);
  [[nodiscard]] SimTruth sim_truth() const;  // empty for a lab run
  // The sim_truth rows as stored (key → JSON text), for export.
  [[nodiscard]] std::map<std::string, std::string> truth() const;

  // One set point with everything measured for it, in one transaction.
  void commit_setpoint(const SetpointRecord& setpoint, const std::vector<SampleRecord>& samples,
                       const std::vector<ReadbackRecord>& readbacks, const std::vector<EventRecord>& events,
                       const std::optional<Vec3>& true_field_uT = std::nullopt,
                       const std::optional<ReferenceRecord>& reference = std::nullopt,
                       const std::map<SensorKind, Vec3>& sensor_true_fields_uT = {});
  // An event outside a set point (start, stop, interruption), committed at once.
  void add_event(const EventRecord& event);
  // After a write failed for want of space (StoreWriteFailed): moves the write-ahead log into the database and
  // empties it, so that the few bytes of a final status may fit again. False when that failed too.
  bool make_room() noexcept;

  // Number of committed set points = index of the next one.
  [[nodiscard]] int committed_setpoints() const;
  [[nodiscard]] std::vector<SetpointRecord> setpoints() const;
  [[nodiscard]] std::vector<SampleRecord> samples(SensorKind sensor) const;  // by set point, then time
  [[nodiscard]] std::vector<SensorKind> sensors() const;                     // in the order of their names
  [[nodiscard]] std::vector<ReadbackRecord> readbacks() const;
  [[nodiscard]] std::vector<EventRecord> events() const;
  // The scalar reference's |B| per set point (runs with [campaign.reference]; empty otherwise), by set point.
  [[nodiscard]] std::map<int, ReferenceRecord> reference_readings() const;
  // Mean true field during each set point's dwell (simulated runs), by set point index: at the cage centre, over
  // every chip's sample instants.
  [[nodiscard]] std::map<int, Vec3> true_fields() const;
  // The true field each chip saw: at its position, averaged over its own sample instants (simulated runs; empty
  // for runs recorded before it). By sensor, then set point.
  [[nodiscard]] std::map<SensorKind, std::map<int, Vec3>> sensor_true_fields() const;

 private:
  RunStore(std::filesystem::path dir, std::unique_ptr<Database> db, bool writer);
  void leave_wal() noexcept;

  std::filesystem::path dir_;
  std::unique_ptr<Database> db_;
  bool writer_ = false;  // opened to write: it leaves the file in rollback mode when it closes
};

}  // namespace hh::store

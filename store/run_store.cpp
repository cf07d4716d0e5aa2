// SPDX-License-Identifier: MIT
#include "store/run_store.hpp"

#include <fmt/format.h>

#include "common/errors.hpp"
#include "store/sqlite_handle.hpp"

namespace hh::store {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE run_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE sim_truth (key TEXT PRIMARY KEY, json TEXT NOT NULL);
CREATE TABLE setpoints (
  setpoint INTEGER PRIMARY KEY, step_index INTEGER NOT NULL, step_kind TEXT NOT NULL, role TEXT NOT NULL,
  commanded_x_uT REAL NOT NULL, commanded_y_uT REAL NOT NULL, commanded_z_uT REAL NOT NULL,
  coils_off INTEGER NOT NULL, orbit_t_s REAL,
  current_x_A REAL NOT NULL, current_y_A REAL NOT NULL, current_z_A REAL NOT NULL,
  settle_s REAL NOT NULL, t_start_s REAL NOT NULL, t_end_s REAL NOT NULL, utc TEXT NOT NULL);
CREATE TABLE samples (
  setpoint INTEGER NOT NULL REFERENCES setpoints(setpoint), sensor TEXT NOT NULL, t_s REAL NOT NULL,
  raw_x INTEGER NOT NULL, raw_y INTEGER NOT NULL, raw_z INTEGER NOT NULL,
  x_uT REAL NOT NULL, y_uT REAL NOT NULL, z_uT REAL NOT NULL, temperature_C REAL, flags INTEGER NOT NULL);
CREATE INDEX samples_by_sensor ON samples (sensor, setpoint, t_s);
CREATE TABLE readbacks (
  setpoint INTEGER NOT NULL REFERENCES setpoints(setpoint), axis TEXT NOT NULL, t_s REAL NOT NULL,
  set_current_A REAL NOT NULL, set_voltage_V REAL NOT NULL, voltage_V REAL NOT NULL, current_A REAL NOT NULL,
  mode TEXT NOT NULL, protection TEXT NOT NULL, output_on INTEGER NOT NULL);
CREATE TABLE events (
  id INTEGER PRIMARY KEY AUTOINCREMENT, t_s REAL NOT NULL, utc TEXT NOT NULL, setpoint INTEGER,
  severity TEXT NOT NULL, source TEXT NOT NULL, message TEXT NOT NULL);
CREATE TABLE true_fields (
  setpoint INTEGER PRIMARY KEY REFERENCES setpoints(setpoint),
  true_x_uT REAL NOT NULL, true_y_uT REAL NOT NULL, true_z_uT REAL NOT NULL);
)sql";

// Added after schema 1 was first written: created on create and on every open, so that a run recorded before it
// can still be resumed (and read: it simply has no rows).
constexpr const char* kReferenceTable = R"sql(
CREATE TABLE IF NOT EXISTS reference_readings (
  setpoint INTEGER PRIMARY KEY REFERENCES setpoints(setpoint), t_s REAL NOT NULL,
  magnitude_uT REAL NOT NULL, sigma_uT REAL NOT NULL, readings INTEGER NOT NULL, scatter_uT REAL);
)sql";

// The same for the true field per sensor (simulated runs).
constexpr const char* kSensorTruthTable = R"sql(
CREATE TABLE IF NOT EXISTS sensor_true_fields (
  setpoint INTEGER NOT NULL REFERENCES setpoints(setpoint), sensor TEXT NOT NULL,
  true_x_uT REAL NOT NULL, true_y_uT REAL NOT NULL, true_z_uT REAL NOT NULL, PRIMARY KEY (setpoint, sensor));
)sql";

std::filesystem::path store_file(const std::filesystem::path& dir) { return dir / "run.sqlite"; }

void insert_event(Database& db, const EventRecord& e) {
  Statement s(db.handle(), "INSERT INTO events (t_s, utc, setpoint, severity, source, message) VALUES (?,?,?,?,?,?)");
  s.bind(1, e.t_s)
      .bind(2, e.utc)
      .bind(3, e.setpoint)
      .bind(4, std::string_view(to_string(e.severity)))
      .bind(5, e.source)
      .bind(6, e.message)
      .run();
}

}  // namespace

RunStore::RunStore(std::filesystem::path dir, std::unique_ptr<Database> db, bool writer)
    : dir_(std::move(dir)), db_(std::move(db)), writer_(writer) {}
RunStore::RunStore(RunStore&&) noexcept = default;
RunStore& RunStore::operator=(RunStore&& other) noexcept {
  if (this != &other) {
    leave_wal();
    dir_ = std::move(other.dir_);
    db_ = std::move(other.db_);
    writer_ = other.writer_;
  }
  return *this;
}
RunStore::~RunStore() { leave_wal(); }

void RunStore::leave_wal() noexcept {
  // A closed run is one file. In WAL mode every reader (report, export, an archive's copy) needs run.sqlite-wal
  // and -shm beside it, creates them when missing, and a read-only reader cannot remove them again; in
  // rollback mode a closed database needs neither. The writer reopens in WAL (open). Best effort: while
  // another connection is open SQLite keeps WAL, which is as safe.
  if (!writer_ || !db_) return;
  try {
    db_->exec("PRAGMA journal_mode=DELETE");
  } catch (...) {
  }
}

void RunStore::refuse_non_file_store(const std::filesystem::path& dir) {
  // SQLite says "disk I/O error" or "unable to open database file" for a directory (exit 1, as if the disk
  // failed): this is input, and named as such.
  std::error_code ec;
  const auto status = std::filesystem::status(store_file(dir), ec);
  if (!ec && !std::filesystem::is_regular_file(status))
    throw InputError(fmt::format("{}: is {}, not a run store (an SQLite file)", store_file(dir).string(),
                                 std::filesystem::is_directory(status) ? "a directory" : "not a regular file"));
}

void RunStore::check_new_run_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto status = std::filesystem::status(dir, ec);
  if (!std::filesystem::exists(status)) return;
  if (!std::filesystem::is_directory(status))
    throw InputError(fmt::format("{}: exists and is not a directory; choose another --out", dir.string()));
  if (std::filesystem::exists(store_file(dir))) {
    refuse_non_file_store(dir);
    throw InputError(
        fmt::format("{}: already holds a run (run.sqlite); use --resume or another --out", dir.string()));
  }
  if (!std::filesystem::is_empty(dir, ec) || ec)
    throw InputError(
        fmt::format("{}: not empty and not a run directory; choose an empty or new --out", dir.string()));
}

RunStore RunStore::create(const std::filesystem::path& dir, bool durable) {
  check_new_run_dir(dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the run directory: {}", dir.string(), ec.message()));
  auto db = std::make_unique<Database>(store_file(dir).string(), Database::Mode::create);
  db->exec("PRAGMA journal_mode=WAL");
  db->exec(durable ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
  db->exec("PRAGMA foreign_keys=ON");
  {
    Transaction t(*db);
    db->exec(kSchema);
    db->exec(kReferenceTable);
    db->exec(kSensorTruthTable);
    Statement(db->handle(), "INSERT INTO run_meta VALUES ('schema_version', ?)")
        .bind(1, std::to_string(kSchemaVersion))
        .run();
    t.commit();
  }
  return RunStore(dir, std::move(db), true);
}

RunStore RunStore::open(const std::filesystem::path& dir, bool read_only) {
  if (!std::filesystem::exists(store_file(dir)))
    throw InputError(fmt::format("{}: not a run directory (no run.sqlite)", dir.string()));
  refuse_non_file_store(dir);
  auto db = std::make_unique<Database>(store_file(dir).string(),
                                       read_only ? Database::Mode::read_only : Database::Mode::read_write);
  if (!read_only) {
    db->exec("PRAGMA journal_mode=WAL");  // a resumed run writes as a new one does (create)
    db->exec("PRAGMA foreign_keys=ON");
  }
  RunStore store(dir, std::move(db), !read_only);
  std::optional<std::string> version;
  try {
    version = store.meta(meta_key::schema_version);
  } catch (const StoreDamaged& e) {
    // Truncated, or not SQLite at all: say so with SQLite's words, not "not a run store".
    throw StoreDamaged(fmt::format("{}: run.sqlite is malformed ({})", dir.string(), e.what()));
  } catch (const std::runtime_error&) {  // an SQLite database without our tables: the message below
  }
  if (version != std::to_string(kSchemaVersion))
    throw InputError(fmt::format("{}: run.sqlite is not a harness run store of schema {} (found {})", dir.string(),
                                 kSchemaVersion, version.value_or("none")));
  try {
    store.db_->exec(kReferenceTable);  // a run recorded before the table existed: resumable all the same
    store.db_->exec(kSensorTruthTable);
  } catch (const std::runtime_error&) {
    // A read-only copy of such a run: it has no readings, which reference_readings() says.
  }
  return store;
}

bool RunStore::make_room() noexcept {
  try {
    db_->exec("PRAGMA wal_checkpoint(TRUNCATE)");
    return true;
  } catch (...) {
    return false;
  }
}

void RunStore::set_meta(std::string_view key, std::string_view value) {
  Statement(db_->handle(),
            "INSERT INTO run_meta (key, value) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET value = excluded.value")
      .bind(1, key)
      .bind(2, value)
      .run();
}

std::optional<std::string> RunStore::meta(std::string_view key) const {
  Statement s(db_->handle(), "SELECT value FROM run_meta WHERE key = ?");
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return s.column_text(0);
}

std::map<std::string, std::string> RunStore::all_meta() const {
  std::map<std::string, std::string> out;
  Statement s(db_->handle(), "SELECT key, value FROM run_meta");
  while (s.step()) out.emplace(s.column_text(0), s.column_text(1));
  return out;
}

void RunStore::set_truth(const SimTruth& truth) {
  Transaction t(*db_);
  Statement s(db_->handle(),
              "INSERT INTO sim_truth (key, json) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET json = excluded.json");
  for (const auto& [key, json] : to_entries(truth)) s.bind(1, key).bind(2, json).run();
  t.commit();
}

SimTruth RunStore::sim_truth() const { return from_entries(truth()); }

std::map<std::string, std::string> RunStore::truth() const {
  std::map<std::string, std::string> out;
  Statement s(db_->handle(), "SELECT key, json FROM sim_truth");
  while (s.step()) out.emplace(s.column_text(0), s.column_text(1));
  return out;
}

void RunStore::commit_setpoint(const SetpointRecord& p, const std::vector<SampleRecord>& samples,
                               const std::vector<ReadbackRecord>& readbacks, const std::vector<EventRecord>& events,
                               const std::optional<Eigen::Vector3d>& true_field_uT,
                               const std::optional<ReferenceRecord>& reference,
                               const std::map<SensorKind, Eigen::Vector3d>& sensor_true_fields_uT) {
  Transaction t(*db_);
  Statement(db_->handle(), "INSERT INTO setpoints VALUES (?,?,?,?, ?,?,?, ?,?, ?,?,?, ?,?,?,?)")
      .bind(1, p.index)
      .bind(2, p.step_index)
      .bind(3, std::string_view(to_string(p.step_kind)))
      .bind(4, std::string_view(to_string(p.role)))
      .bind(5, p.commanded_uT[0])
      .bind(6, p.commanded_uT[1])
      .bind(7, p.commanded_uT[2])
      .bind(8, p.coils_off ? 1 : 0)
      .bind(9, p.orbit_t_s)
      .bind(10, p.current_A[0])
      .bind(11, p.current_A[1])
      .bind(12, p.current_A[2])
      .bind(13, p.settle_s)
      .bind(14, p.t_start_s)
      .bind(15, p.t_end_s)
      .bind(16, p.utc)
      .run();
  Statement sample(db_->handle(), "INSERT INTO samples VALUES (?,?,?, ?,?,?, ?,?,?, ?,?)");
  for (const auto& s : samples) {
    sample.bind(1, p.index).bind(2, std::string_view(to_string(s.sensor))).bind(3, s.t_s);
    for (int k = 0; k < 3; ++k) sample.bind(4 + k, s.raw_counts[static_cast<std::size_t>(k)]);
    for (int k = 0; k < 3; ++k) sample.bind(7 + k, s.field_uT[k]);
    sample.bind(10, s.temperature_C).bind(11, static_cast<std::int64_t>(s.flags)).run();
  }
  Statement readback(db_->handle(), "INSERT INTO readbacks VALUES (?,?,?, ?,?,?,?, ?,?,?)");
  for (const auto& r : readbacks)
    readback.bind(1, p.index)
        .bind(2, std::string_view(to_string(r.axis)))
        .bind(3, r.t_s)
        .bind(4, r.set_current_A)
        .bind(5, r.set_voltage_V)
        .bind(6, r.voltage_V)
        .bind(7, r.current_A)
        .bind(8, std::string_view(to_string(r.mode)))
        .bind(9, std::string_view(to_string(r.protection)))
        .bind(10, r.output_on ? 1 : 0)
        .run();
  for (auto e : events) {
    e.setpoint = p.index;
    insert_event(*db_, e);
  }
  if (true_field_uT)
    Statement(db_->handle(), "INSERT INTO true_fields VALUES (?,?,?,?)")
        .bind(1, p.index)
        .bind(2, (*true_field_uT)[0])
        .bind(3, (*true_field_uT)[1])
        .bind(4, (*true_field_uT)[2])
        .run();
  for (const auto& [sensor, v] : sensor_true_fields_uT)
    Statement(db_->handle(), "INSERT INTO sensor_true_fields VALUES (?,?,?,?,?)")
        .bind(1, p.index)
        .bind(2, to_string(sensor))
        .bind(3, v[0])
        .bind(4, v[1])
        .bind(5, v[2])
        .run();
  if (reference)
    Statement(db_->handle(), "INSERT INTO reference_readings VALUES (?,?,?,?,?,?)")
        .bind(1, p.index)
        .bind(2, reference->t_s)
        .bind(3, reference->magnitude_uT)
        .bind(4, reference->sigma_uT)
        .bind(5, static_cast<std::int64_t>(reference->readings))
        .bind(6, reference->scatter_uT)
        .run();
  t.commit();
}

void RunStore::add_event(const EventRecord& event) { insert_event(*db_, event); }

int RunStore::committed_setpoints() const {
  Statement s(db_->handle(), "SELECT COUNT(*) FROM setpoints");
  s.step();
  return static_cast<int>(s.column_int(0));
}

std::vector<SetpointRecord> RunStore::setpoints() const {
  std::vector<SetpointRecord> out;
  Statement s(db_->handle(), "SELECT * FROM setpoints ORDER BY setpoint");
  while (s.step()) {
    SetpointRecord p;
    p.index = static_cast<int>(s.column_int(0));
    p.step_index = static_cast<int>(s.column_int(1));
    const std::string kind = s.column_text(2), role = s.column_text(3);
    const std::string where = fmt::format("{}: setpoints row {}", store_file(dir_).string(), p.index);
    p.step_kind = required(parse_step_kind(kind), where, "step_kind", kind);
    p.role = required(parse_setpoint_role(role), where, "role", role);
    p.commanded_uT = Eigen::Vector3d(s.column_double(4), s.column_double(5), s.column_double(6));
    p.coils_off = s.column_int(7) != 0;
    if (!s.column_is_null(8)) p.orbit_t_s = s.column_double(8);
    p.current_A = Eigen::Vector3d(s.column_double(9), s.column_double(10), s.column_double(11));
    p.settle_s = s.column_double(12);
    p.t_start_s = s.column_double(13);
    p.t_end_s = s.column_double(14);
    p.utc = s.column_text(15);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<SampleRecord> RunStore::samples(SensorKind sensor) const {
  std::vector<SampleRecord> out;
  Statement s(db_->handle(), "SELECT * FROM samples WHERE sensor = ? ORDER BY setpoint, t_s");
  s.bind(1, std::string_view(to_string(sensor)));
  while (s.step()) {
    SampleRecord r;
    r.setpoint = static_cast<int>(s.column_int(0));
    r.sensor = sensor;
    r.t_s = s.column_double(2);
    r.raw_counts = {s.column_int(3), s.column_int(4), s.column_int(5)};
    r.field_uT = Eigen::Vector3d(s.column_double(6), s.column_double(7), s.column_double(8));
    if (!s.column_is_null(9)) r.temperature_C = s.column_double(9);
    r.flags = static_cast<std::uint32_t>(s.column_int(10));
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<SensorKind> RunStore::sensors() const {
  std::vector<SensorKind> out;
  Statement s(db_->handle(), "SELECT DISTINCT sensor FROM samples ORDER BY sensor");
  while (s.step()) {
    const std::string name = s.column_text(0);
    out.push_back(required(parse_sensor_kind(name), store_file(dir_).string() + ": samples", "sensor", name));
  }
  return out;
}

std::vector<ReadbackRecord> RunStore::readbacks() const {
  std::vector<ReadbackRecord> out;
  Statement s(db_->handle(), "SELECT * FROM readbacks ORDER BY setpoint, axis");
  while (s.step()) {
    ReadbackRecord r;
    r.setpoint = static_cast<int>(s.column_int(0));
    const std::string where = fmt::format("{}: readbacks of set point {}", store_file(dir_).string(), r.setpoint);
    const std::string axis = s.column_text(1), mode = s.column_text(7), protection = s.column_text(8);
    r.axis = required(parse_axis(axis), where, "axis", axis);
    r.t_s = s.column_double(2);
    r.set_current_A = s.column_double(3);
    r.set_voltage_V = s.column_double(4);
    r.voltage_V = s.column_double(5);
    r.current_A = s.column_double(6);
    r.mode = required(parse_regulation(mode), where, "mode", mode);
    r.protection = required(parse_protection(protection), where, "protection", protection);
    r.output_on = s.column_int(9) != 0;
    out.push_back(r);
  }
  return out;
}

std::vector<EventRecord> RunStore::events() const {
  std::vector<EventRecord> out;
  Statement s(db_->handle(), "SELECT t_s, utc, setpoint, severity, source, message FROM events ORDER BY id");
  while (s.step()) {
    EventRecord e;
    e.t_s = s.column_double(0);
    e.utc = s.column_text(1);
    if (!s.column_is_null(2)) e.setpoint = static_cast<int>(s.column_int(2));
    const std::string severity = s.column_text(3);
    e.severity = required(parse_severity(severity), store_file(dir_).string() + ": events", "severity", severity);
    e.source = s.column_text(4);
    e.message = s.column_text(5);
    out.push_back(std::move(e));
  }
  return out;
}

std::map<int, ReferenceRecord> RunStore::reference_readings() const {
  std::map<int, ReferenceRecord> out;
  if (!Statement(db_->handle(), "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'reference_readings'")
           .step())
    return out;
  Statement s(db_->handle(), "SELECT * FROM reference_readings ORDER BY setpoint");
  while (s.step()) {
    ReferenceRecord r;
    r.setpoint = static_cast<int>(s.column_int(0));
    r.t_s = s.column_double(1);
    r.magnitude_uT = s.column_double(2);
    r.sigma_uT = s.column_double(3);
    r.readings = static_cast<int>(s.column_int(4));
    if (!s.column_is_null(5)) r.scatter_uT = s.column_double(5);
    out.emplace(r.setpoint, r);
  }
  return out;
}

std::map<int, Eigen::Vector3d> RunStore::true_fields() const {
  std::map<int, Eigen::Vector3d> out;
  Statement s(db_->handle(), "SELECT * FROM true_fields ORDER BY setpoint");
  while (s.step())
    out.emplace(static_cast<int>(s.column_int(0)),
                Eigen::Vector3d{s.column_double(1), s.column_double(2), s.column_double(3)});
  return out;
}

}  // namespace hh::store

namespace hh::store {

std::map<SensorKind, std::map<int, Eigen::Vector3d>> RunStore::sensor_true_fields() const {
  std::map<SensorKind, std::map<int, Eigen::Vector3d>> out;
  // A read-only copy of a run recorded before the table existed has none.
  Statement exists(db_->handle(), "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'sensor_true_fields'");
  if (!exists.step()) return out;
  Statement s(db_->handle(), "SELECT * FROM sensor_true_fields ORDER BY sensor, setpoint");
  while (s.step()) {
    const std::string name = s.column_text(1);
    const SensorKind sensor =
        required(parse_sensor_kind(name), store_file(dir_).string() + ": sensor_true_fields", "sensor", name);
    out[sensor].emplace(static_cast<int>(s.column_int(0)),
                        Eigen::Vector3d{s.column_double(2), s.column_double(3), s.column_double(4)});
  }
  return out;
}

}  // namespace hh::store

// SPDX-License-Identifier: MIT
#include "calib_io/run_listing.hpp"

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "calib_io/calibration_file.hpp"
#include "common/eigen_json.hpp"
#include "common/errors.hpp"

namespace hh::calib_io {
namespace {

namespace fs = std::filesystem;

bool is_run(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "results.json", ec) || fs::is_regular_file(dir / "run.sqlite", ec);
}

std::string text_of(const nlohmann::json& node, const char* key) {
  const auto it = node.find(key);
  return it != node.end() && it->is_string() ? it->get<std::string>() : std::string();
}

ListedRun read_run(const fs::path& dir) {
  ListedRun r;
  r.dir = dir.string();
  const fs::path results = dir / "results.json";
  std::error_code ec;
  if (!fs::is_regular_file(results, ec)) {
    r.status = "unreported";
    return r;
  }
  r.reported = true;
  const nlohmann::json j = campaign_document(results.string());
  const nlohmann::json run = j.value("run", nlohmann::json::object());
  r.scenario = text_of(run, "scenario");
  r.started_utc = text_of(run, "started_utc");
  r.status = text_of(run, "status");
  r.verdict = text_of(run, "verdict");
  r.mode = text_of(run, "mode");
  r.cage_sha256 = text_of(run, "cage_sha256");
  for (const auto& [name, node] : j.at("sensors").items()) {
    ListedSensor s;
    s.name = name;
    s.verdict = text_of(node, "verdict");
    s.model = text_of(node, "accuracy_claim_model");
    if (s.model.empty()) s.model = "vector";
    try {
      const LoadedCalibration c = load_calibration(results.string(), name, s.model);
      s.Kc_diagonal = c.Kc.diagonal();
      s.bc_uT = c.bc;
    } catch (const InputError& e) {
      s.note = e.what();  // a refused calibration is part of the record, not a failure of the listing
    }
    const nlohmann::json accuracy = node.value("accuracy", nlohmann::json::object()).value(s.model, nlohmann::json());
    if (accuracy.is_object() && accuracy.contains("vector_U95_uT") && accuracy.at("vector_U95_uT").is_number())
      s.vector_U95_uT = accuracy.at("vector_U95_uT").get<double>();
    r.sensors.push_back(std::move(s));
  }
  return r;
}

void collect(const fs::path& dir, std::vector<fs::path>& found) {
  if (is_run(dir)) {
    found.push_back(dir);
    return;
  }
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
       !ec && it != end; it.increment(ec)) {
    if (!it->is_directory(ec) || it->is_symlink(ec)) {
      if (it->is_symlink(ec)) it.disable_recursion_pending();
      continue;
    }
    if (is_run(it->path())) {
      found.push_back(it->path());
      it.disable_recursion_pending();  // a run's own subdirectories are not runs
    }
  }
}

nlohmann::json optional_number(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

}  // namespace

std::vector<ListedRun> list_runs(const std::vector<std::string>& dirs) {
  std::vector<fs::path> found;
  for (const auto& d : dirs) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) throw InputError(fmt::format("{}: no such directory", d));
    collect(fs::path(d), found);
  }
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  std::vector<ListedRun> runs;
  for (const auto& p : found) runs.push_back(read_run(p));
  std::stable_sort(runs.begin(), runs.end(), [](const ListedRun& a, const ListedRun& b) {
    if (a.reported != b.reported) return a.reported;
    if (a.started_utc != b.started_utc) return a.started_utc > b.started_utc;  // ISO 8601 UTC: text order is time
    return a.dir < b.dir;
  });
  return runs;
}

nlohmann::json runs_json(const std::vector<ListedRun>& runs) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : runs) {
    nlohmann::json sensors = nlohmann::json::object();
    for (const auto& s : r.sensors)
      sensors[s.name] = {{"verdict", s.verdict},
                         {"model", s.model},
                         {"Kc_diagonal", s.Kc_diagonal ? json_of(*s.Kc_diagonal) : nlohmann::json()},
                         {"bc_uT", s.bc_uT ? json_of(*s.bc_uT) : nlohmann::json()},
                         {"vector_U95_uT", optional_number(s.vector_U95_uT)},
                         {"note", s.note}};
    list.push_back({{"dir", r.dir},
                    {"reported", r.reported},
                    {"scenario", r.scenario},
                    {"started_utc", r.started_utc},
                    {"status", r.status},
                    {"verdict", r.verdict},
                    {"mode", r.mode},
                    {"cage_sha256", r.cage_sha256},
                    {"sensors", std::move(sensors)}});
  }
  return {{"runs", std::move(list)}};
}

nlohmann::ordered_json runs_records(const std::vector<ListedRun>& runs) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& r : runs) {
    auto row = [&](const ListedSensor* s) {
      nlohmann::ordered_json o;
      o["dir"] = r.dir;
      o["scenario"] = r.scenario;
      o["started_utc"] = r.started_utc;
      o["status"] = r.status;
      o["verdict"] = r.verdict;
      o["mode"] = r.mode;
      o["sensor"] = s ? s->name : "";
      o["sensor_verdict"] = s ? s->verdict : "";
      o["model"] = s ? s->model : "";
      const char* kc[] = {"Kc_xx", "Kc_yy", "Kc_zz"};
      const char* bc[] = {"bc_x_uT", "bc_y_uT", "bc_z_uT"};
      for (int k = 0; k < 3; ++k)
        o[kc[k]] = s && s->Kc_diagonal ? nlohmann::ordered_json((*s->Kc_diagonal)(k)) : nlohmann::ordered_json();
      for (int k = 0; k < 3; ++k)
        o[bc[k]] = s && s->bc_uT ? nlohmann::ordered_json((*s->bc_uT)(k)) : nlohmann::ordered_json();
      o["vector_U95_uT"] =
          s && s->vector_U95_uT ? nlohmann::ordered_json(*s->vector_U95_uT) : nlohmann::ordered_json();
      rows.push_back(std::move(o));
    };
    if (r.sensors.empty()) row(nullptr);
    for (const auto& s : r.sensors) row(&s);
  }
  return rows;
}

}  // namespace hh::calib_io

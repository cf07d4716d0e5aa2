// SPDX-License-Identifier: MIT
#include "reports/csv_export.hpp"

#include <fstream>

#include <fmt/format.h>

#include "common/errors.hpp"

namespace hh::reports {
namespace {

class CsvFile {
 public:
  CsvFile(const std::filesystem::path& file, const std::string& header) : path_(file), out_(file, std::ios::trunc) {
    if (!out_) throw InputError(fmt::format("{}: cannot write", file.string()));
    out_ << header << '\n';
  }
  std::ofstream& out() { return out_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

// Full precision, so a round trip through the CSV loses nothing.
std::string g(double v) { return fmt::format("{:.17g}", v); }

}  // namespace

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::vector<std::filesystem::path> export_csv(const analysis::RunRecord& run, const std::filesystem::path& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create: {}", out_dir.string(), ec.message()));
  std::vector<std::filesystem::path> written;

  {
    CsvFile f(out_dir / "setpoints.csv",
              "setpoint,step_index,step_kind,role,commanded_x_uT,commanded_y_uT,commanded_z_uT,coils_off,orbit_t_s,"
              "current_x_A,current_y_A,current_z_A,settle_s,t_start_s,t_end_s,utc");
    for (const auto& p : run.setpoints) {
      f.out() << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.index, p.step_index,
                             to_string(p.step_kind), to_string(p.role), g(p.commanded_uT[0]), g(p.commanded_uT[1]),
                             g(p.commanded_uT[2]), p.coils_off ? 1 : 0, p.orbit_t_s ? g(*p.orbit_t_s) : "",
                             g(p.current_A[0]), g(p.current_A[1]), g(p.current_A[2]), g(p.settle_s), g(p.t_start_s),
                             g(p.t_end_s), p.utc);
    }
    written.push_back(f.path());
  }
  {
    CsvFile f(out_dir / "samples.csv",
              "setpoint,sensor,t_s,raw_x,raw_y,raw_z,x_uT,y_uT,z_uT,flags,role,commanded_x_uT,commanded_y_uT,"
              "commanded_z_uT");
    for (const auto& [sensor, samples] : run.samples)
      for (const auto& s : samples) {
        const auto* p = run.setpoint(s.setpoint);
        f.out() << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.setpoint, to_string(s.sensor),
                               g(s.t_s), s.raw_counts[0], s.raw_counts[1], s.raw_counts[2], g(s.field_uT[0]),
                               g(s.field_uT[1]), g(s.field_uT[2]), s.flags, p ? to_string(p->role) : "",
                               p ? g(p->commanded_uT[0]) : "", p ? g(p->commanded_uT[1]) : "",
                               p ? g(p->commanded_uT[2]) : "");
      }
    written.push_back(f.path());
  }
  {
    CsvFile f(out_dir / "readbacks.csv",
              "setpoint,axis,t_s,set_current_A,set_voltage_V,voltage_V,current_A,mode,protection,output_on");
    for (const auto& r : run.readbacks)
      f.out() << fmt::format("{},{},{},{},{},{},{},{},{},{}\n", r.setpoint, to_string(r.axis), g(r.t_s),
                             g(r.set_current_A), g(r.set_voltage_V), g(r.voltage_V), g(r.current_A),
                             to_string(r.mode), to_string(r.protection), r.output_on ? 1 : 0);
    written.push_back(f.path());
  }
  {
    CsvFile f(out_dir / "events.csv", "t_s,utc,setpoint,severity,source,message");
    for (const auto& e : run.events)
      f.out() << fmt::format("{},{},{},{},{},{}\n", g(e.t_s), e.utc, e.setpoint ? std::to_string(*e.setpoint) : "",
                             to_string(e.severity), csv_field(e.source), csv_field(e.message));
    written.push_back(f.path());
  }
  {
    CsvFile f(out_dir / "metadata.csv", "key,value");
    for (const auto& [k, v] : run.meta) f.out() << csv_field(k) << ',' << csv_field(v) << '\n';
    written.push_back(f.path());
  }
  if (!run.true_fields.empty()) {
    CsvFile f(out_dir / "true_fields.csv", "setpoint,true_x_uT,true_y_uT,true_z_uT");
    for (const auto& [i, v] : run.true_fields) f.out() << fmt::format("{},{},{},{}\n", i, g(v[0]), g(v[1]), g(v[2]));
    written.push_back(f.path());
    CsvFile t(out_dir / "truth.csv", "key,json");
    for (const auto& [k, v] : store::to_entries(run.truth)) t.out() << csv_field(k) << ',' << csv_field(v) << '\n';
    written.push_back(t.path());
  }
  return written;
}

}  // namespace hh::reports

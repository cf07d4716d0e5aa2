// SPDX-License-Identifier: MIT
#include "calib_io/run_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

#include <fmt/format.h>

#include "calib/chi_square.hpp"
#include "common/errors.hpp"
#include "common/html_escape.hpp"

namespace hh::calib_io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kAxes = "xyz";

std::string results_of(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("{}: not a run directory (no such directory)", dir));
  const fs::path p = fs::path(dir) / "results.json";
  if (!fs::is_regular_file(p, ec))
    throw InputError(
        fmt::format("{}: no results.json (`harness report {}` makes one from its run.sqlite)", p.string(), dir));
  return p.string();
}

std::string run_text(const nlohmann::json& run, const char* key) {
  const auto it = run.find(key);
  return it != run.end() && it->is_string() ? it->get<std::string>() : std::string();
}

bool is_common(const std::string& source) {
  return std::any_of(std::begin(kCommonCageLines), std::end(kCommonCageLines),
                     [&](const char* s) { return source == s; });
}

struct Split {
  double independent_var = 0;  // the total less the common lines
  double common_sigma = 0;     // the common lines' σ (their variances summed)
};

// One parameter's total σ split into the lines two runs on one cage share and the rest. `index` 0..8: Kc
// row-major, 9..11: bc.
Split split_of(const CampaignParameters& p, int index, bool share) {
  const double total = index < 9 ? p.sigma_total_Kc(index / 3, index % 3) : p.sigma_total_bc(index - 9);
  double common_var = 0;
  if (share)
    for (const auto& l : p.lines)
      if (l.stated && is_common(l.source)) {
        const double s = index < 9 ? l.sigma_Kc(index / 3, index % 3) : l.sigma_bc(index - 9);
        common_var += s * s;
      }
  common_var = std::min(common_var, total * total);
  return {total * total - common_var, std::sqrt(common_var)};
}

bool lines_stated(const CampaignParameters& p) {
  return std::any_of(p.lines.begin(), p.lines.end(), [](const auto& l) { return l.stated && is_common(l.source); });
}

SensorComparison compare_sensor(LoadedCalibration a, LoadedCalibration b, const std::string& model, bool same_cage,
                                double fail_p) {
  SensorComparison s;
  s.sensor = a.sensor;
  s.model = model;
  s.a = std::move(a);
  s.b = std::move(b);
  for (const auto* c : {&s.a, &s.b})
    if (!c->campaign)
      throw InputError(
          fmt::format("{}: no total σ (sigma_total_Kc is null: the campaign has no budget for "
                      "this model), so no change can be judged",
                      c->source));
  const CampaignParameters& pa = *s.a.campaign;
  const CampaignParameters& pb = *s.b.campaign;
  if (pa.symmetric_gauge != pb.symmetric_gauge)
    throw InputError(fmt::format("{} and {}: one gives the symmetric gauge and the other not: not comparable",
                                 s.a.source, s.b.source));
  s.symmetric_gauge = pa.symmetric_gauge;
  // The common lines cancel only when both runs state them: otherwise each run's total counts whole.
  const bool share = same_cage && lines_stated(pa) && lines_stated(pb);
  if (share)
    for (const char* l : kCommonCageLines) s.common_lines.emplace_back(l);
  for (int i = 0; i < 12; ++i) {
    // The symmetric gauge's Kc is symmetric: its lower triangle repeats the upper one and is no parameter.
    if (s.symmetric_gauge && i < 9 && i / 3 > i % 3) continue;
    ParameterChange c;
    if (i < 9) {
      c.name = fmt::format("Kc_{}{}", kAxes[i / 3], kAxes[i % 3]);
      c.a = pa.Kc(i / 3, i % 3);
      c.b = pb.Kc(i / 3, i % 3);
    } else {
      c.name = fmt::format("bc_{}", kAxes[i - 9]);
      c.unit = "uT";
      c.a = pa.bc(i - 9);
      c.b = pb.bc(i - 9);
    }
    c.difference = c.b - c.a;
    const Split sa = split_of(pa, i, share);
    const Split sb = split_of(pb, i, share);
    // The common error is one error seen through two runs' sensitivities: fully correlated, its part of the
    // difference is |σ_a − σ_b| (zero when the two campaigns are alike).
    const double dc = sa.common_sigma - sb.common_sigma;
    c.sigma = std::sqrt(sa.independent_var + sb.independent_var + dc * dc);
    if (c.sigma > 0) {
      c.z = c.difference / c.sigma;
      s.chi2 += c.z * c.z;
      ++s.dof;
    } else if (c.difference != 0) {
      throw InputError(fmt::format("{} and {}: parameter {} differs ({:.9g}) with a stated σ of zero", s.a.source,
                                   s.b.source, c.name, c.difference));
    }
    s.parameters.push_back(std::move(c));
  }
  s.chi2_p = s.dof > 0 ? calib::chi_square_upper_tail(s.chi2, s.dof) : 1.0;
  s.changed = s.chi2_p < fail_p;
  std::vector<std::size_t> order(s.parameters.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return std::abs(s.parameters[x].z) > std::abs(s.parameters[y].z);
  });
  for (std::size_t k = 0; k < 3 && k < order.size(); ++k) s.largest.push_back(s.parameters[order[k]].name);
  return s;
}

// z = NaN never occurs (σ = 0 with a difference is refused); JSON numbers stay finite.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

bool RunComparison::any_changed() const {
  return std::any_of(sensors.begin(), sensors.end(), [](const auto& s) { return s.changed; });
}

RunComparison compare_runs(const std::string& run_a, const std::string& run_b, const CompareOptions& options) {
  if (!(options.fail_p > 0 && options.fail_p < 1))
    throw InputError(fmt::format("--fail-p {}: must be between 0 and 1", options.fail_p));
  RunComparison c;
  c.run_a = run_a;
  c.run_b = run_b;
  c.fail_p = options.fail_p;
  const std::string ra = results_of(run_a);
  const std::string rb = results_of(run_b);
  const std::vector<std::string> na = campaign_sensors(ra);
  const std::vector<std::string> nb = campaign_sensors(rb);
  std::vector<std::string> both;
  for (const auto& n : na)
    if (std::find(nb.begin(), nb.end(), n) != nb.end()) both.push_back(n);
  if (both.empty())
    throw InputError(fmt::format("{} (sensors {}) and {} (sensors {}): no sensor in both", ra, fmt::join(na, ", "),
                                 rb, fmt::join(nb, ", ")));
  std::sort(both.begin(), both.end());
  for (const auto& name : both) {
    LoadedCalibration a = load_calibration(ra, name, options.model);
    LoadedCalibration b = load_calibration(rb, name, options.model);
    if (c.sensors.empty()) {
      // "The same cage file": the SHA-256 of its text each run recorded (run_meta cage_sha256), byte for byte.
      c.cage_sha256_a = run_text(a.run, "cage_sha256");
      c.cage_sha256_b = run_text(b.run, "cage_sha256");
      c.same_cage = !c.cage_sha256_a.empty() && c.cage_sha256_a == c.cage_sha256_b;
    }
    c.sensors.push_back(compare_sensor(std::move(a), std::move(b), options.model, c.same_cage, options.fail_p));
  }
  return c;
}

nlohmann::json comparison_json(const RunComparison& c) {
  nlohmann::json j;
  j["run_a"] = c.run_a;
  j["run_b"] = c.run_b;
  j["same_cage"] = c.same_cage;
  j["cage_sha256_a"] = c.cage_sha256_a;
  j["cage_sha256_b"] = c.cage_sha256_b;
  j["fail_p"] = c.fail_p;
  j["sensors"] = nlohmann::json::object();
  for (const auto& s : c.sensors) {
    nlohmann::json params = nlohmann::json::array();
    for (const auto& p : s.parameters)
      params.push_back({{"name", p.name},
                        {"unit", p.unit},
                        {"a", p.a},
                        {"b", p.b},
                        {"difference", p.difference},
                        {"sigma", p.sigma},
                        {"z", number(p.z)}});
    j["sensors"][s.sensor] = {{"model", s.model},
                              {"verdict", s.changed ? "changed" : "unchanged"},
                              {"chi2", s.chi2},
                              {"dof", s.dof},
                              {"chi2_p", s.chi2_p},
                              {"largest", s.largest},
                              {"common_lines", s.common_lines},
                              {"symmetric_gauge", s.symmetric_gauge},
                              {"parameters", std::move(params)}};
  }
  return j;
}

std::string comparison_html(const RunComparison& c) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>harness compare</title>\n"
      "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}table{border-collapse:collapse}"
      "td,th{border:1px solid #999;padding:.2em .5em;text-align:right}th{background:#eee}"
      ".changed{color:#a00;font-weight:bold}.unchanged{color:#070;font-weight:bold}"
      "tr.big td{background:#fdd}</style></head><body>\n";
  h += fmt::format(
      "<h1>Calibrations compared</h1>\n<p>A: <code>{}</code> (started {})<br>B: <code>{}</code> "
      "(started {})</p>\n",
      html_escape(c.run_a), html_escape(c.sensors.empty() ? "" : run_text(c.sensors[0].a.run, "started_utc")),
      html_escape(c.run_b), html_escape(c.sensors.empty() ? "" : run_text(c.sensors[0].b.run, "started_utc")));
  h += c.same_cage ? fmt::format(
                         "<p>Same cage file (SHA-256 {}): its coil-matrix and supply lines are counted "
                         "once.</p>\n",
                         html_escape(c.cage_sha256_a))
                   : "<p>Different cage files (or none recorded): each run's total σ counts whole.</p>\n";
  for (const auto& s : c.sensors) {
    h += fmt::format(
        "<h2>{} ({})</h2>\n<p class=\"{}\">{}: χ² = {:.2f} over {} parameters, p = {:.3g} (threshold "
        "{:g}); largest: {}</p>\n",
        html_escape(s.sensor), html_escape(s.model), s.changed ? "changed" : "unchanged",
        s.changed ? "Changed beyond its uncertainty" : "Unchanged", s.chi2, s.dof, s.chi2_p, c.fail_p,
        html_escape(fmt::format("{}", fmt::join(s.largest, ", "))));
    h += "<table><tr><th>parameter</th><th>A</th><th>B</th><th>B − A</th><th>σ</th><th>z</th></tr>\n";
    for (const auto& p : s.parameters)
      h += fmt::format(
          "<tr{}><td style=\"text-align:left\">{}{}</td><td>{:.7f}</td><td>{:.7f}</td><td>{:+.3e}</td>"
          "<td>{:.3e}</td><td>{:+.2f}</td></tr>\n",
          std::abs(p.z) > 3 ? " class=\"big\"" : "", html_escape(p.name), p.unit.empty() ? "" : " (µT)", p.a, p.b,
          p.difference, p.sigma, p.z);
    h += "</table>\n";
  }
  h += "</body></html>\n";
  return h;
}

}  // namespace hh::calib_io

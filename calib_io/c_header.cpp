// SPDX-License-Identifier: MIT
#include "calib_io/c_header.hpp"

#include <algorithm>
#include <cctype>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "calib_io/c_text.hpp"
#include "calib_io/calibration_json.hpp"
#include "common/echo.hpp"
#include "common/eigen_json.hpp"
#include "common/errors.hpp"
#include "common/version.hpp"

namespace hh::calib_io {
namespace {

std::string num(double v) { return fmt::format("{:.17g}", v); }

std::string text_of(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j.at(key).is_string() ? j.at(key).get<std::string>() : std::string("unknown");
}

std::string matrix_c(const std::string& name, const Eigen::Matrix3d& m, const Eigen::Matrix3d& s, const char* unit) {
  std::string out =
      fmt::format("/* {}; 1σ in the comment after each row. */\nstatic const double {}[3][3] = {{\n", unit, name);
  for (int r = 0; r < 3; ++r)
    out += fmt::format("    {{{}, {}, {}}}, /* 1σ {:.3g} {:.3g} {:.3g} */\n", num(m(r, 0)), num(m(r, 1)),
                       num(m(r, 2)), s(r, 0), s(r, 1), s(r, 2));
  return out + "};\n";
}

std::string vector_c(const std::string& name, const Eigen::Vector3d& v, const Eigen::Vector3d& s, const char* unit) {
  return fmt::format("static const double {}[3] = {{{}, {}, {}}}; /* {}; 1σ {:.3g} {:.3g} {:.3g} */\n", name,
                     num(v.x()), num(v.y()), num(v.z()), unit, s.x(), s.y(), s.z());
}

// The body of the apply function in one precision ("double" or "float").
std::string apply_c(const std::string& id, const LoadedCalibration& c, const char* type, const char* suffix) {
  const bool t = c.temperature.has_value();
  const std::size_t n = c.disturbances.size();
  const std::string cast = std::string("(") + type + ")";
  std::string out =
      fmt::format("static inline void {}_apply{}(const {} raw[3], {}{}{} h[3]) {{\n", id, suffix, type,
                  t ? std::string(type) + " temperature_C, " : "",
                  n ? fmt::format("const {} current_A[{}], {}_state* state, ", type, n, id) : std::string(), type);
  if (t) out += fmt::format("    const {0} dT = temperature_C - {1}{2}_T0_C;\n", type, cast, id);
  if (n) {
    // The undisturbed reading u = raw − Σ m·i − Σ r·s, s updated from this sample's currents first.
    out += fmt::format(
        "    {0} u[3];\n    int i, j;\n    for (i = 0; i < 3; ++i) u[i] = raw[i];\n"
        "    for (j = 0; j < {1}; ++j) {{\n"
        "        const int on = current_A[j] > {2}{3}_zero_A[j] || current_A[j] < -{2}{3}_zero_A[j];\n"
        "        if (state && on) state->last[j] = (signed char)(current_A[j] > 0 ? 1 : -1);\n"
        "        for (i = 0; i < 3; ++i) {{\n"
        "            u[i] -= {2}{3}_m[j][i] * current_A[j];\n"
        "            if (state && !on) u[i] -= {2}{3}_r[j][i] * ({0})state->last[j];\n"
        "        }}\n    }}\n",
        type, n, cast, id);
    out += "    for (i = 0; i < 3; ++i) {\n";
  } else {
    out += "    int i;\n    for (i = 0; i < 3; ++i) {\n";
  }
  for (int j = 0; j < 3; ++j)
    out += t ? fmt::format("        const {0} k{1} = {2}{3}_Kc[i][{1}] + dT * {2}{3}_Kc_per_C[i][{1}];\n", type, j,
                           cast, id)
             : fmt::format("        const {0} k{1} = {2}{3}_Kc[i][{1}];\n", type, j, cast, id);
  out += t ? fmt::format("        const {0} b = {1}{2}_bc[i] + dT * {1}{2}_bc_per_C[i];\n", type, cast, id)
           : fmt::format("        const {0} b = {1}{2}_bc[i];\n", type, cast, id);
  out += n ? "        h[i] = k0 * u[0] + k1 * u[1] + k2 * u[2] + b;\n    }\n}\n"
           : "        h[i] = k0 * raw[0] + k1 * raw[1] + k2 * raw[2] + b;\n    }\n}\n";
  return out;
}

}  // namespace

std::string c_header(const LoadedCalibration& c, const std::string& id, const std::string& exported_utc) {
  if (!is_c_identifier_prefix(id)) throw InputError(fmt::format("--name {}: not a C identifier prefix", echo(id)));
  std::string guard = id + "_CALIBRATION_H";
  std::transform(guard.begin(), guard.end(), guard.begin(), [](unsigned char ch) { return std::toupper(ch); });
  const nlohmann::json& p = c.provenance;
  // Every text below comes from files and command lines (a samples path, a results.json's sensor name, version and
  // date strings): it goes into the comment escaped (c_comment_text) and into NAME_provenance() as a string
  // literal, never raw.
  const std::vector<std::pair<std::string, std::string>> provenance = {
      {"model", c.model_text()},
      {"software",
       fmt::format("harness {}, git revision {}",
                   p.contains("software_version") ? text_of(p, "software_version") : std::string(version_number()),
                   p.contains("git_revision") ? text_of(p, "git_revision") : std::string(git_revision()))},
      {"calibration file", fmt::format("{}, SHA-256 {}", c.source, c.file_sha256)},
      {"samples",
       p.contains("input") && p.at("input").is_object()
           ? fmt::format("{}, SHA-256 {}", text_of(p.at("input"), "file"), text_of(p.at("input"), "sha256"))
           : "see the calibration file"},
      {"calibrated", p.contains("created_utc") ? text_of(p, "created_utc") : text_of(p, "run_started_utc")},
      {"exported", exported_utc}};
  std::string comment, literal;
  for (auto [key, value] : provenance) {
    // C99 compilers need take no string literal over 4095 characters: each value is cut at 600 bytes (the
    // calibration file, named by its SHA-256, holds it whole).
    if (value.size() > 600) {
      std::size_t cut = 600;
      while (cut > 0 && (static_cast<unsigned char>(value[cut]) & 0xC0) == 0x80) --cut;  // a character boundary
      value = fmt::format("{}... ({} bytes)", value.substr(0, cut), value.size());
    }
    comment += fmt::format(" *   {:<17} {}\n", key + ":", c_comment_text(value));
    literal += fmt::format("\n        {}", c_string_literal(key + ": " + value + "\n"));
  }
  std::string out = fmt::format(
      "/* {0}: magnetometer calibration (C99, no dependencies).\n"
      " *\n"
      " *   h = Kc * raw + bc{1}\n"
      " *\n"
      " * raw and h in µT{2}. Generated by harness calibration export; its provenance (texts escaped here, exact\n"
      " * in {0}_provenance()):\n"
      "{3}"
      " */\n"
      "#ifndef {4}\n#define {4}\n\n",
      id, c.temperature ? "  with Kc = Kc + dT * Kc_per_C, bc = bc + dT * bc_per_C, dT = temperature_C - T0_C" : "",
      c.temperature ? "; temperatures in °C" : "", comment, guard);
  out += matrix_c(id + "_Kc", c.Kc, c.sigma_Kc, "Kc, dimensionless, row-major");
  out += vector_c(id + "_bc", c.bc, c.sigma_bc, "bc, µT");
  if (c.temperature) {
    out += fmt::format("#define {}_HAS_TEMPERATURE 1\nstatic const double {}_T0_C = {}; /* °C */\n",
                       guard.substr(0, guard.size() - 14), id, num(c.temperature->reference_C));
    out += matrix_c(id + "_Kc_per_C", c.temperature->Kc_per_C, c.temperature->sigma_Kc_per_C, "Kc_per_C, 1/°C");
    out += vector_c(id + "_bc_per_C", c.temperature->bc_per_C, c.temperature->sigma_bc_per_C, "bc_per_C, µT/°C");
  }
  if (!c.disturbances.empty()) {
    const std::size_t n = c.disturbances.size();
    std::string names, m, r, zero;
    for (std::size_t j = 0; j < n; ++j) {
      const auto& d = c.disturbances[j];
      const Eigen::Vector3d rem = d.remanence_uT.value_or(Eigen::Vector3d::Zero());
      // The names are the samples' column names, text from files: escaped, as the provenance is.
      const std::string name = c_comment_text(d.name);
      names += j ? ", " : "";
      names += name;
      m += fmt::format("    {{{}, {}, {}}}, /* {}; 1σ {:.3g} {:.3g} {:.3g} */\n", num(d.coupling_uT_per_A.x()),
                       num(d.coupling_uT_per_A.y()), num(d.coupling_uT_per_A.z()), name, d.sigma_uT_per_A.x(),
                       d.sigma_uT_per_A.y(), d.sigma_uT_per_A.z());
      r += fmt::format("    {{{}, {}, {}}}, /* {}{} */\n", num(rem.x()), num(rem.y()), num(rem.z()), name,
                       d.remanence_uT ? fmt::format("; 1σ {:.3g} {:.3g} {:.3g}", d.sigma_remanence_uT.x(),
                                                    d.sigma_remanence_uT.y(), d.sigma_remanence_uT.z())
                                      : std::string(": not fitted"));
      zero += j ? ", " : "";
      zero += num(d.zero_tolerance_A);
    }
    out += fmt::format(
        "\n/* On-board disturbances, raw frame: raw = K*B + b + sum m[j]*current_A[j] + sum r[j]*s[j], s[j] the\n"
        " * sign of channel j's last current that was on while it is off (|current_A[j]| <= zero_A[j]), else 0.\n"
        " * Channels, in the order of current_A: {1}. */\n"
        "#define {0}_DISTURBANCE_CHANNELS {2}\n"
        "/* m, µT/A, one row per channel. */\nstatic const double {3}_m[{2}][3] = {{\n{4}}};\n"
        "/* r, µT after a positive current (the core's remanence), one row per channel. */\n"
        "static const double {3}_r[{2}][3] = {{\n{5}}};\n"
        "static const double {3}_zero_A[{2}] = {{{6}}}; /* A */\n"
        "/* The remanence state the apply functions keep: zero it ({{0}}) when the currents start from zero;\n"
        " * NULL leaves the remanence in h. */\n"
        "typedef struct {{\n    signed char last[{2}];\n}} {3}_state;\n",
        guard.substr(0, guard.size() - 14), names, n, id, m, r, zero);
  }
  out += fmt::format("\n/* The calibrated field h (µT) of one raw sample (µT){}. */\n",
                     c.disturbances.empty() ? "" : ", with the channels' currents (A)") +
         apply_c(id, c, "double", "");
  out += "\n/* The same in single precision (about 1e-7 relative), for processors without a double unit. */\n" +
         apply_c(id, c, "float", "_f");
  out += fmt::format(
      "\n/* The provenance above, exactly, one \"key: value\" line each. */\n"
      "static inline const char* {}_provenance(void) {{\n    return{};\n}}\n",
      id, literal);
  return out + "\n#endif\n";
}

std::string export_csv(const LoadedCalibration& c) {
  std::string out = "quantity,row,column,value,sigma,unit\n";
  auto matrix = [&](const char* q, const Eigen::Matrix3d& m, const Eigen::Matrix3d& s, const char* unit) {
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        out += fmt::format("{},{},{},{},{},{}\n", q, r + 1, k + 1, num(m(r, k)), num(s(r, k)), unit);
  };
  auto vector = [&](const char* q, const Eigen::Vector3d& v, const Eigen::Vector3d& s, const char* unit) {
    for (int r = 0; r < 3; ++r) out += fmt::format("{},{},,{},{},{}\n", q, r + 1, num(v[r]), num(s[r]), unit);
  };
  matrix("Kc", c.Kc, c.sigma_Kc, "1");
  vector("bc", c.bc, c.sigma_bc, "uT");
  if (c.temperature) {
    out += fmt::format("T0,,,{},,degC\n", num(c.temperature->reference_C));
    matrix("Kc_per_C", c.temperature->Kc_per_C, c.temperature->sigma_Kc_per_C, "1/degC");
    vector("bc_per_C", c.temperature->bc_per_C, c.temperature->sigma_bc_per_C, "uT/degC");
  }
  for (const auto& d : c.disturbances) {  // the column is the channel's name
    for (int r = 0; r < 3; ++r)
      out +=
          fmt::format("m,{},{},{},{},uT/A\n", r + 1, d.name, num(d.coupling_uT_per_A[r]), num(d.sigma_uT_per_A[r]));
    if (d.remanence_uT)
      for (int r = 0; r < 3; ++r)
        out +=
            fmt::format("r,{},{},{},{},uT\n", r + 1, d.name, num((*d.remanence_uT)[r]), num(d.sigma_remanence_uT[r]));
    out += fmt::format("zero_A,,{},{},,A\n", d.name, num(d.zero_tolerance_A));
  }
  return out;
}

}  // namespace hh::calib_io

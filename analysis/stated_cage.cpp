#include "analysis/stated_cage.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cage/supply_profile.hpp"
#include "common/toml_config.hpp"

namespace hh::analysis {
namespace {

double non_negative(const TomlSection& s, const std::string& key, double x) {
  if (!std::isfinite(x) || x < 0) s.fail(key, fmt::format("uncertainties must be finite and >= 0, got {}", x));
  return x;
}

Eigen::Vector3d vec3_of(const TomlSection& s, const std::string& key) {
  const auto v = s.vec3(key);
  return {non_negative(s, key, v[0]), non_negative(s, key, v[1]), non_negative(s, key, v[2])};
}

// One figure for all three axes, or one per axis.
Eigen::Vector3d per_axis(const TomlSection& s, const std::string& key) {
  if (s.type_of(key) == "array") return vec3_of(s, key);
  return Eigen::Vector3d::Constant(non_negative(s, key, s.number(key)));
}

// A relative figure of half or more is a percentage written by mistake.
void require_relative(const TomlSection& s, const std::string& key, const Eigen::Vector3d& r) {
  if (r.maxCoeff() >= 0.5)
    s.fail(key, fmt::format("{} is a relative figure (0.0005 = 0.05 %), not a percentage", r.maxCoeff()));
}

}  // namespace

StatedUncertainty parse_stated_uncertainty(const TomlSection& s, const Eigen::Matrix3d& C) {
  StatedUncertainty u;
  const bool per_element = s.has("matrix_sigma_uT_per_A");
  const bool relative = s.has("matrix_relative_sigma");
  if (per_element == relative)
    s.fail(relative ? "matrix_relative_sigma" : "matrix_sigma_uT_per_A",
           "give either matrix_sigma_uT_per_A = [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]] (µT/A, 1σ per element) "
           "or matrix_relative_sigma = r or [rx, ry, rz] (relative, 1σ per coil axis)");
  if (per_element) {
    const auto rows = s.vec3_list("matrix_sigma_uT_per_A");
    if (rows.size() != 3)
      s.fail("matrix_sigma_uT_per_A", fmt::format("must be 3 rows of 3, got {} rows", rows.size()));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        u.matrix_sigma_uT_per_A(r, c) =
            non_negative(s, "matrix_sigma_uT_per_A", rows[std::size_t(r)][std::size_t(c)]);
  } else {
    const Eigen::Vector3d r = per_axis(s, "matrix_relative_sigma");
    require_relative(s, "matrix_relative_sigma", r);
    for (int j = 0; j < 3; ++j) u.matrix_sigma_uT_per_A.col(j).setConstant(r(j) * C.col(j).norm());
  }
  u.ambient_sigma_uT = vec3_of(s, "ambient_sigma_uT");
  if (s.has("current_gain_sigma_relative")) {
    u.current_gain_sigma = per_axis(s, "current_gain_sigma_relative");
    require_relative(s, "current_gain_sigma_relative", u.current_gain_sigma);
  }
  if (s.has("current_offset_sigma_A")) u.current_offset_sigma_A = per_axis(s, "current_offset_sigma_A");
  u.source = s.string("source");
  if (u.source.find_first_not_of(" \t") == std::string::npos)
    s.fail("source", "must say what the statement rests on (a characterisation run, a certificate)");
  s.reject_unknown();
  return u;
}

std::optional<StatedCage> stated_cage(const RunRecord& run) {
  const auto text = run.meta_value(store::meta_key::cage_text);
  if (!text) return std::nullopt;
  const std::string file = run.meta_value(store::meta_key::cage_path).value_or("cage_text");
  const TomlDocument doc = TomlDocument::parse(*text, file);
  const TomlSection root = doc.root();
  const auto coil = root.optional_section("coil");
  if (!coil || !coil->has("matrix_uT_per_A")) return std::nullopt;
  StatedCage c;
  const auto rows = coil->vec3_list("matrix_uT_per_A");
  if (rows.size() != 3) coil->fail("matrix_uT_per_A", fmt::format("must be 3 rows of 3, got {}", rows.size()));
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.coil_uT_per_A(r, k) = rows[std::size_t(r)][std::size_t(k)];
  if (const auto axes = root.optional_section("axes")) {
    int relays = 0;
    for (int a = 0; a < 3; ++a) {
      const auto axis = axes->optional_section(std::string(1, "xyz"[a]));
      if (!axis) continue;
      // The read-back register has the set point's scale on the supported supplies: the same step.
      if (const auto* p = cage::builtin_profile(axis->string_or("profile", "")))
        c.supplies[std::size_t(a)].setpoint_step_A = c.supplies[std::size_t(a)].readback_step_A = p->current_step_A();
      c.supplies[std::size_t(a)].has_readback = true;
      relays += axis->string_or("polarity", "") == "relay";
    }
    c.offset_follows_polarity = relays == 3;
  }
  if (const auto u = root.optional_section("uncertainty"))
    c.uncertainty = parse_stated_uncertainty(*u, c.coil_uT_per_A);
  return c;
}

}  // namespace hh::analysis

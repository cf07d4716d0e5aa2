// SPDX-License-Identifier: MIT
#include "cage/characterization.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "common/errors.hpp"
#include "common/toml_config.hpp"

namespace hh::cage {

std::vector<Eigen::Vector3d> characterization_design(const CageConfig& config,
                                                     const CharacterizationOptions& options) {
  Eigen::Vector3d amplitude;
  for (const auto& axis : config.axes) {
    const double by_current = options.current_fraction * axis.max_current_A;
    const double column = config.coil_matrix_uT_per_A.col(axis.index).norm();
    const double by_field = options.field_fraction * config.limits.max_field_uT / (std::sqrt(2.0) * column);
    amplitude(axis.index) = quantise_current(axis.profile, std::min(by_current, by_field));
  }
  // Two levels per axis: ±a, or a/2 and a for a unipolar axis.
  auto levels = [&](int k) -> std::array<double, 2> {
    const double a = amplitude(k);
    if (config.axes[static_cast<std::size_t>(k)].polarity == PolarityMethod::none)
      return {quantise_current(config.axes[static_cast<std::size_t>(k)].profile, a / 2), a};
    return {-a, a};
  };
  std::vector<Eigen::Vector3d> singles, pairs;
  for (int k = 0; k < 3; ++k)
    for (const double v : levels(k)) {
      Eigen::Vector3d i = Eigen::Vector3d::Zero();
      i(k) = v;
      singles.push_back(i);
    }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      for (const double va : levels(a))
        for (const double vb : levels(b)) {
          Eigen::Vector3d i = Eigen::Vector3d::Zero();
          i(a) = va;
          i(b) = vb;
          pairs.push_back(i);
        }
  std::vector<Eigen::Vector3d> design;
  const int zeros = std::max(1, options.zero_repeats);
  design.push_back(Eigen::Vector3d::Zero());
  design.insert(design.end(), singles.begin(), singles.end());
  if (zeros >= 3) design.push_back(Eigen::Vector3d::Zero());
  design.insert(design.end(), pairs.begin(), pairs.end());
  if (zeros >= 2) design.push_back(Eigen::Vector3d::Zero());
  return design;
}

CoilModelFit fit_coil_model(const std::vector<CharacterizationPoint>& points) {
  const auto n = static_cast<Eigen::Index>(points.size());
  constexpr Eigen::Index p = 4;
  if (n < p + 1)
    throw InputError(fmt::format("characterisation: {} points cannot determine the 12 coil-model parameters", n));
  Eigen::MatrixXd a(n, p);
  Eigen::MatrixXd b(n, 3);
  for (Eigen::Index r = 0; r < n; ++r) {
    const auto& pt = points[static_cast<std::size_t>(r)];
    a.row(r) << pt.currents_A.x(), pt.currents_A.y(), pt.currents_A.z(), 1.0;
    b.row(r) = pt.mean_field_uT.transpose();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < p)
    throw InputError("characterisation: the design does not excite every axis independently (rank-deficient)");
  const Eigen::MatrixXd x = qr.solve(b);  // 4 x 3: column k = [C(k,0), C(k,1), C(k,2), ambient(k)]
  const Eigen::MatrixXd residual = b - a * x;
  const Eigen::MatrixXd ata_inv = (a.transpose() * a).inverse();
  CoilModelFit fit;
  fit.points = static_cast<int>(n);
  for (Eigen::Index k = 0; k < 3; ++k) {
    const double rss = residual.col(k).squaredNorm();
    const double s2 = rss / static_cast<double>(n - p);
    fit.residual_rms_uT(k) = std::sqrt(rss / static_cast<double>(n));
    for (int j = 0; j < 3; ++j) {
      fit.matrix_uT_per_A(k, j) = x(j, k);
      fit.matrix_sigma_uT_per_A(k, j) = std::sqrt(s2 * ata_inv(j, j));
    }
    fit.ambient_uT(k) = x(3, k);
    fit.ambient_sigma_uT(k) = std::sqrt(s2 * ata_inv(3, 3));
    // Parameter order: C(k, 0..2) at 3k.., ambient(k) at 9 + k; the field components are fitted independently.
    const std::array<Eigen::Index, 4> at = {3 * k, 3 * k + 1, 3 * k + 2, 9 + k};
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t j = 0; j < 4; ++j)
        fit.covariance(at[i], at[j]) = s2 * ata_inv(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  }
  for (Eigen::Index r = 0; r < n; ++r) fit.residuals_uT.emplace_back(residual.row(r).transpose());
  return fit;
}

ReferenceUncertainty parse_reference_uncertainty(const std::string& text) {
  ReferenceUncertainty u;
  std::istringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "source") {
      u.source = value;
      continue;
    }
    double x = 0;
    std::size_t used = 0;
    try {
      x = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (eq == std::string::npos || used != value.size() || !std::isfinite(x) || x < 0)
      throw InputError(
          fmt::format("reference uncertainty '{}': item '{}' must be KEY=VALUE with a number >= 0 "
                      "(keys scale_ppm, angle_arcsec, offset_nT, source)",
                      text, item));
    constexpr double arcsec = 3.14159265358979323846 / (180.0 * 3600.0);
    if (key == "scale_ppm")
      u.scale_relative = x * 1e-6;
    else if (key == "angle_arcsec")
      u.angle_rad = x * arcsec;
    else if (key == "offset_nT")
      u.offset_uT.setConstant(x * 1e-3);
    else
      throw InputError(
          fmt::format("reference uncertainty '{}': unknown item '{}' (keys scale_ppm, angle_arcsec, "
                      "offset_nT, source)",
                      text, key));
  }
  return u;
}

Eigen::Matrix<double, 12, 12> combined_coil_model_covariance(const CoilModelFit& fit,
                                                             const ReferenceUncertainty& reference) {
  // Sources: E(k, m) at 3k + m (9), o(k) at 9 + k (3).
  Eigen::Matrix<double, 12, 12> jacobian = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 12, 1> variance = Eigen::Matrix<double, 12, 1>::Zero();
  for (int k = 0; k < 3; ++k) {
    for (int m = 0; m < 3; ++m) {
      for (int j = 0; j < 3; ++j) jacobian(3 * k + j, 3 * k + m) = fit.matrix_uT_per_A(m, j);
      jacobian(9 + k, 3 * k + m) = fit.ambient_uT(m);
      const double s = k == m ? reference.scale_relative : reference.angle_rad;
      variance(3 * k + m) = s * s;
    }
    jacobian(9 + k, 9 + k) = 1.0;
    variance(9 + k) = reference.offset_uT(k) * reference.offset_uT(k);
  }
  return fit.covariance + jacobian * variance.asDiagonal() * jacobian.transpose();
}

CageUncertainty characterized_uncertainty(const Eigen::Matrix<double, 12, 12>& covariance,
                                          const std::optional<CageUncertainty>& previous, std::string source) {
  CageUncertainty u;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      u.matrix_sigma_uT_per_A(r, c) = std::sqrt(std::max(0.0, covariance(3 * r + c, 3 * r + c)));
  for (int k = 0; k < 3; ++k) u.ambient_sigma_uT(k) = std::sqrt(std::max(0.0, covariance(9 + k, 9 + k)));
  // What a characterisation cannot see is carried over: the supplies' offsets (common to every point, inside
  // the fitted ambient only as far as a sweep is asymmetric) and the offset only the negative polarity carries.
  if (previous) {
    u.current_offset_sigma_A = previous->current_offset_sigma_A;
    u.current_polarity_offset_sigma_A = previous->current_polarity_offset_sigma_A;
  }
  u.source = std::move(source);
  return u;
}

CageUncertainty vector_characterization_uncertainty(const CoilModelFit& fit,
                                                    const std::optional<ReferenceUncertainty>& reference,
                                                    const std::optional<CageUncertainty>& previous,
                                                    const std::string& reference_name, const std::string& when) {
  const std::string basis =
      !reference ? "statistical only: the reference's own uncertainty was not stated"
      : reference->source.empty()
          ? fmt::format("with the reference's stated {:.0f} ppm scale, {:.1f} arcsec angle, {:.2f} nT offset",
                        reference->scale_relative * 1e6, reference->angle_rad * 180 * 3600 / 3.14159265358979323846,
                        reference->offset_uT.maxCoeff() * 1e3)
          : "with the reference's stated uncertainty (" + reference->source + ")";
  const std::string source =
      fmt::format("vector characterisation {} against {} ({} points), {}", when, reference_name, fit.points, basis);
  return characterized_uncertainty(reference ? combined_coil_model_covariance(fit, *reference) : fit.covariance,
                                   previous, source);
}

std::vector<CharacterizationPoint> run_characterization(Cage& cage, FieldReference& reference,
                                                        const CharacterizationOptions& options,
                                                        const CharacterizationProgress& progress) {
  const auto design = characterization_design(cage.config(), options);
  for (const auto& currents : design) (void)plan_currents(cage.config(), currents);  // all checked before energising
  std::vector<CharacterizationPoint> points;
  for (const auto& currents : design) {
    const FieldResult r = cage.apply_currents(currents);
    CharacterizationPoint pt;
    pt.currents_A = r.currents_A;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
    const int n = std::max(2, options.samples_per_point);
    for (int s = 0; s < n; ++s) {
      const Eigen::Vector3d v = reference.sample_uT();
      sum += v;
      sum2 += v.cwiseProduct(v);
    }
    pt.samples = n;
    pt.mean_field_uT = sum / n;
    const Eigen::Vector3d var = ((sum2 - sum.cwiseProduct(sum) / n) / (n - 1)).cwiseMax(0.0);
    pt.sigma_mean_uT = (var / n).cwiseSqrt();
    points.push_back(pt);
    if (progress) progress(points.size(), design.size(), pt);
  }
  cage.de_energise();
  return points;
}

namespace {
bool is_table_header(const std::string& line, std::string& name) {
  const auto start = line.find_first_not_of(" \t");
  if (start == std::string::npos || line[start] != '[') return false;
  const bool array = line.compare(start, 2, "[[") == 0;
  const auto open = start + (array ? 2 : 1);
  const auto close = line.find(']', open);
  if (close == std::string::npos) return false;
  name = line.substr(open, close - open);
  name.erase(0, name.find_first_not_of(" \t"));
  name.erase(name.find_last_not_of(" \t") + 1);
  return true;
}

// Change of [ ] nesting over a line of a TOML value, ignoring strings and comments.
int bracket_balance(const std::string& line) {
  int depth = 0;
  char quote = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote) {
      if (c == '\\' && quote == '"')
        ++i;
      else if (c == quote)
        quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      break;
    } else if (c == '[') {
      ++depth;
    } else if (c == ']') {
      --depth;
    }
  }
  return depth;
}

std::string row_text(const Eigen::Matrix3d& m, int r) {
  return fmt::format("[{:.6f}, {:.6f}, {:.6f}]", m(r, 0), m(r, 1), m(r, 2));
}

// `text` with every table named `name` or `name.*` removed and `replacement` written where the first of them was
// (appended when there was none; nothing is written for an empty replacement).
std::string replace_tables(const std::string& text, const std::string& name, const std::string& replacement) {
  std::istringstream in(text);
  std::ostringstream out;
  bool skipping = false;
  bool written = replacement.empty();
  std::vector<std::string> held;  // comment/blank lines just before the next table: they belong to it
  int depth = 0;  // inside a multi-line array value, a line starting with '[' is a row, not a table header
  for (std::string line; std::getline(in, line);) {
    std::string table;
    const bool header = depth == 0 && is_table_header(line, table);
    if (!header) depth += bracket_balance(line);
    if (header) {
      const bool ours = table == name || table.starts_with(name + ".");
      if (skipping && !ours) {
        for (const auto& h : held) out << h << "\n";
        held.clear();
      }
      held.clear();
      if (ours) {
        if (!written) {
          out << replacement << "\n";
          written = true;
        }
        skipping = true;
        continue;
      }
      skipping = false;
    }
    if (skipping) {
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '#')
        held.push_back(line);
      else
        held.clear();
      continue;
    }
    out << line << "\n";
  }
  if (!written) out << "\n" << replacement;
  return out.str();
}

std::string coil_table_text(const Eigen::Matrix3d& matrix, const Eigen::Matrix3d& sigma,
                            const Eigen::Vector3d& ambient, const Eigen::Vector3d& ambient_sigma,
                            const std::string& comment) {
  std::ostringstream coil;
  coil << "[coil]\n";
  std::istringstream comment_lines(comment);
  for (std::string line; std::getline(comment_lines, line);) coil << "# " << line << "\n";
  coil << "matrix_uT_per_A = [\n";
  for (int r = 0; r < 3; ++r) coil << "  " << row_text(matrix, r) << (r < 2 ? ",\n" : "\n");
  coil << "]\n";
  coil << "matrix_sigma_uT_per_A = [\n";
  for (int r = 0; r < 3; ++r) coil << "  " << row_text(sigma, r) << (r < 2 ? ",\n" : "\n");
  coil << "]\n";
  coil << fmt::format("ambient_uT = [{:.4f}, {:.4f}, {:.4f}]\n", ambient.x(), ambient.y(), ambient.z());
  coil << fmt::format("ambient_sigma_uT = [{:.4f}, {:.4f}, {:.4f}]\n", ambient_sigma.x(), ambient_sigma.y(),
                      ambient_sigma.z());
  return coil.str();
}

std::string checked(const std::string& text, const std::string& file_name) {
  (void)parse_cage_config(TomlDocument::parse(text, file_name));  // never write a file we cannot read back
  return text;
}
}  // namespace

std::string updated_cage_config_text(const std::string& original_text, const std::string& file_name,
                                     const CoilModelFit& fit, const std::string& comment,
                                     const std::optional<CageUncertainty>& uncertainty) {
  const std::string coil =
      coil_table_text(fit.matrix_uT_per_A, fit.matrix_sigma_uT_per_A, fit.ambient_uT, fit.ambient_sigma_uT, comment);
  const std::string text = replace_tables(original_text, "coil", coil);
  return checked(replace_tables(text, "uncertainty", uncertainty ? cage_uncertainty_toml(*uncertainty) : ""),
                 file_name);
}

std::string updated_cage_config_text(const std::string& original_text, const std::string& file_name,
                                     const Eigen::Matrix3d& matrix_uT_per_A, const Eigen::Vector3d& ambient_uT,
                                     const CageUncertainty& uncertainty, const std::string& comment) {
  const std::string coil = coil_table_text(matrix_uT_per_A, uncertainty.matrix_sigma_uT_per_A, ambient_uT,
                                           uncertainty.ambient_sigma_uT, comment);
  const std::string text = replace_tables(original_text, "coil", coil);
  return checked(replace_tables(text, "uncertainty", cage_uncertainty_toml(uncertainty)), file_name);
}

}  // namespace hh::cage

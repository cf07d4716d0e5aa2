#include "cage/characterization.hpp"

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
  for (int k = 0; k < 3; ++k) {
    const double rss = residual.col(k).squaredNorm();
    const double s2 = rss / static_cast<double>(n - p);
    fit.residual_rms_uT(k) = std::sqrt(rss / static_cast<double>(n));
    for (int j = 0; j < 3; ++j) {
      fit.matrix_uT_per_A(k, j) = x(j, k);
      fit.matrix_sigma_uT_per_A(k, j) = std::sqrt(s2 * ata_inv(j, j));
    }
    fit.ambient_uT(k) = x(3, k);
    fit.ambient_sigma_uT(k) = std::sqrt(s2 * ata_inv(3, 3));
  }
  for (Eigen::Index r = 0; r < n; ++r) fit.residuals_uT.emplace_back(residual.row(r).transpose());
  return fit;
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
}  // namespace

std::string updated_cage_config_text(const std::string& original_text, const std::string& file_name,
                                     const CoilModelFit& fit, const std::string& comment) {
  std::ostringstream coil;
  coil << "[coil]\n";
  std::istringstream comment_lines(comment);
  for (std::string line; std::getline(comment_lines, line);) coil << "# " << line << "\n";
  coil << "matrix_uT_per_A = [\n";
  for (int r = 0; r < 3; ++r) coil << "  " << row_text(fit.matrix_uT_per_A, r) << (r < 2 ? ",\n" : "\n");
  coil << "]\n";
  coil << "matrix_sigma_uT_per_A = [\n";
  for (int r = 0; r < 3; ++r) coil << "  " << row_text(fit.matrix_sigma_uT_per_A, r) << (r < 2 ? ",\n" : "\n");
  coil << "]\n";
  coil << fmt::format("ambient_uT = [{:.4f}, {:.4f}, {:.4f}]\n", fit.ambient_uT.x(), fit.ambient_uT.y(),
                      fit.ambient_uT.z());
  coil << fmt::format("ambient_sigma_uT = [{:.4f}, {:.4f}, {:.4f}]\n", fit.ambient_sigma_uT.x(),
                      fit.ambient_sigma_uT.y(), fit.ambient_sigma_uT.z());

  std::istringstream in(original_text);
  std::ostringstream out;
  bool skipping = false;
  bool written = false;
  std::vector<std::string> held;  // comment/blank lines just before the next table: they belong to it
  int depth = 0;  // inside a multi-line array value, a line starting with '[' is a row, not a table header
  for (std::string line; std::getline(in, line);) {
    std::string table;
    const bool header = depth == 0 && is_table_header(line, table);
    if (!header) depth += bracket_balance(line);
    if (header) {
      const bool ours = table == "coil" || table.starts_with("coil.");
      if (skipping && !ours) {
        for (const auto& h : held) out << h << "\n";
        held.clear();
      }
      held.clear();
      if (ours) {
        if (!written) {
          out << coil.str() << "\n";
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
  if (!written) out << "\n" << coil.str();
  const std::string text = out.str();
  (void)parse_cage_config(TomlDocument::parse(text, file_name));  // never write a file we cannot read back
  return text;
}

}  // namespace hh::cage

// SPDX-License-Identifier: MIT
#pragma once
// The uncertainty budget of a cage calibration. The fit sees commanded fields B = C·I + A computed from the
// configured coil matrix C, ambient A and the known currents I; the true field differs by the cage's own
// errors, and the fit inherits them. Each source of error is carried through the actual fit (GUM, JCGM
// 100:2008, 5.1: first-order propagation; or JCGM 101:2008: Monte Carlo), giving the covariance of the 12
// parameters (Kc, bc) per source and in total.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "metrology/parameters.hpp"

namespace hh::metrology {

// A fit as the analysis runs it: raw dwell means, commanded fields and commanded magnitudes (|B| per set
// point; a scalar reference's reading where there is one) to (Kc, bc). Must be a deterministic, smooth
// function of its inputs (it is evaluated at nearby inputs).
using FitFunction = std::function<FitParams(const Samples& raw_uT, const Samples& commanded_uT,
                                            const Eigen::VectorXd& commanded_magnitude_uT)>;

// The sources, in the order of Budget::lines; a last line "total" follows them.
inline constexpr const char* kSources[] = {"noise", "cage_coil_matrix", "cage_ambient", "supply_current",
                                           "drift", "reference",        "temperature"};
inline constexpr int kSourceCount = 7;

// The stated 1σ uncertainties of the cage and its supplies. Zero means "not stated" (the source contributes
// nothing).
struct CageUncertainty {
  // Covariance of the coil matrix entries, row-major (C₁₁, C₁₂, ..., C₃₃), (µT/A)².
  Eigen::Matrix<double, 9, 9> coil_matrix_covariance = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Vector3d ambient_sigma_uT = Eigen::Vector3d::Zero();
  // Supply accuracy per axis: I_true = I·(1 + g) + o·s with s = sign(I) when the offset follows the polarity
  // relays (a unipolar supply behind an H-bridge), else s = 1.
  Eigen::Vector3d current_gain_sigma = Eigen::Vector3d::Zero();  // relative
  Eigen::Vector3d current_offset_sigma_A = Eigen::Vector3d::Zero();
  bool offset_follows_polarity = true;
  // A further offset p of the negative currents only: I_true = I + p where I < 0 (relay contacts, wiring).
  Eigen::Vector3d current_polarity_offset_sigma_A = Eigen::Vector3d::Zero();
  // Independent per set point and axis: the resolution of the current used (step/√12, see currents.hpp).
  Eigen::Vector3d current_resolution_sigma_A = Eigen::Vector3d::Zero();
  // The ambient's residual after the drift correction, independent per ambient-check interval, constant in it.
  Eigen::Vector3d drift_sigma_uT = Eigen::Vector3d::Zero();
  // Scalar reference: per reading, and the relative error of its own calibration (common to all readings).
  double reference_sigma_uT = 0;
  double reference_scale_sigma = 0;
  // Temperature: a common relative change of the coil constants, α·σ_T (copper's coil geometry and any
  // shunt's temperature coefficient), e.g. 20 ppm/K · 2 K = 4e-5.
  double coil_temperature_scale_sigma = 0;
  // Temperature: the sensor's sensitivity coefficient per raw axis (1/°C, 1σ about zero), acting on the
  // readings through CampaignPoints::temperature_change_C — the board's change over the campaign, which the
  // fit does not model.
  Eigen::Vector3d sensor_scale_tempco_sigma_per_C = Eigen::Vector3d::Zero();
};

// Σ of a coil matrix whose every entry has 1σ = relative·|column of C| (the coil's field in all three
// components: coil constant and axis direction alike). Entries are independent.
[[nodiscard]] Eigen::Matrix<double, 9, 9> coil_covariance_relative(const Eigen::Matrix3d& C_uT_per_A,
                                                                   double relative_sigma);
// Σ from a 1σ per entry (µT/A), entries independent.
[[nodiscard]] Eigen::Matrix<double, 9, 9> coil_covariance_per_element(const Eigen::Matrix3d& sigma_uT_per_A);

// The set points of the fit.
struct CampaignPoints {
  Samples raw_uT;        // dwell means
  Samples raw_sigma_uT;  // their standard errors per axis (the noise source)
  Samples current_A;     // the currents the commanded field is computed from (signed)
  Eigen::Matrix3d coil_uT_per_A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d ambient_uT = Eigen::Vector3d::Zero();
  // Per set point, the index (0-based) of its ambient-check interval; needed when drift_sigma_uT ≠ 0.
  std::vector<int> drift_interval;
  // |B| per set point from a scalar reference; without one, the commanded magnitudes are |C·I + A|.
  std::optional<Eigen::VectorXd> reference_magnitude_uT;
  // The board temperature per set point relative to the campaign's mean (°C), where it is measured; needed
  // when sensor_scale_tempco_sigma_per_C ≠ 0. A scale change ε·ΔT moves a reading by ε·ΔT·(raw − raw at zero
  // field): the zero-field part is what the ambient checks see, and the drift correction removes.
  std::optional<Eigen::VectorXd> temperature_change_C;
  Eigen::Vector3d zero_field_raw_uT = Eigen::Vector3d::Zero();
};

// B = C·I + A per set point.
[[nodiscard]] Samples commanded_fields(const CampaignPoints& points);
// The reference's readings, or |B| of the commanded fields.
[[nodiscard]] Eigen::VectorXd commanded_magnitudes(const CampaignPoints& points);

enum class Propagation { linearised, monte_carlo };
[[nodiscard]] const char* to_string(Propagation method);

struct PropagationOptions {
  Propagation method = Propagation::linearised;
  double step_uT = 1e-3;  // central-difference step on raw, commanded and magnitude values (linearised)
  int draws = 400;        // Monte Carlo draws per source
  std::uint64_t random_seed = 1;
};

struct BudgetLine {
  std::string source;  // one of kSources, or "total"
  Matrix12d covariance = Matrix12d::Zero();
  SourceFigures figures;
};

struct Budget {
  Propagation method = Propagation::linearised;
  FitParams estimate;                              // the fit of the unperturbed inputs
  std::vector<BudgetLine> lines;                   // kSources in order, then "total"
  Matrix12d total_covariance = Matrix12d::Zero();  // sum of the sources' (independent) covariances
  Eigen::Matrix3d sigma_total_Kc = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma_total_bc = Eigen::Vector3d::Zero();               // µT
  [[nodiscard]] const BudgetLine& line(const std::string& source) const;  // throws std::out_of_range
};

// The covariance of (Kc, bc) per source. Linearised: the fit's derivatives with respect to every raw value,
// commanded component and magnitude by central differences (14·N + 1 fits), then each source's covariance
// exactly to first order. Monte Carlo: the inputs of each set point (noise, resolution, drift per interval,
// reference readings) by `draws` refits with them drawn from their distributions (normal; the resolution
// uniform) and the sample covariance; the few common inputs (coil matrix, ambient, supply gain and offset,
// temperature coefficients, the reference's scale) by two refits at ±1σ along each, which has no sampling
// error (100 draws would put up to ±15 % into a σ, the same in every run of a seeded stream). Throws
// std::invalid_argument when sizes disagree or values are not finite or negative where a σ is expected.
[[nodiscard]] Budget propagate_budget(const FitFunction& fit, const CampaignPoints& points,
                                      const CageUncertainty& uncertainty, const PropagationOptions& options = {});

// The same budget with some sources left out (their covariance zero), e.g. only the statistical part.
[[nodiscard]] Budget restrict_budget(const Budget& budget, const std::vector<std::string>& sources);

// A budget whose lines another estimator computed (the joint fit's own covariance per source: calib/joint_fit.hpp),
// with their figures and a last line "total", their sum.
[[nodiscard]] Budget budget_of_lines(const FitParams& estimate, Propagation method,
                                     const std::vector<std::pair<std::string, Matrix12d>>& lines);

}  // namespace hh::metrology

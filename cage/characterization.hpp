// SPDX-License-Identifier: MIT
#pragma once
// Characterisation: drive a design of current combinations (zero, each axis ±, each pair of axes ±±), read a
// reference magnetometer in the cage frame, and fit the coil model B = C·I + B_ambient by linear least squares
// (12 parameters, 3 equations per design point) with residuals and parameter uncertainties. The fitted model
// replaces the [coil] table of the cage configuration.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cage/cage.hpp"
#include "cage/cage_config.hpp"

namespace hh::cage {

// A magnetometer that measures the field in the cage frame (µT): the simulator's ideal reference, or a real
// magnetometer whose readings an independent calibration maps into the cage frame (runner::MagnetometerReference).
class FieldReference {
 public:
  virtual ~FieldReference() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  // Takes one sample now (waiting for its conversion through the Clock where it has one).
  [[nodiscard]] virtual Eigen::Vector3d sample_uT() = 0;
};

// A vector reference's own stated uncertainty (1σ) in the cage frame: its readings are (1 + E)·B + o with
// E(k, k) of σ scale_relative, E(k, m ≠ k) of σ angle_rad (a small rotation or non-orthogonality of its axes)
// and o of σ offset_uT, all fixed over a characterisation (systematic, unlike its noise, which the fit sees).
struct ReferenceUncertainty {
  double scale_relative = 0;
  double angle_rad = 0;
  Eigen::Vector3d offset_uT = Eigen::Vector3d::Zero();
  std::string source;  // "certificate PTB 12345", "the simulator's ideal reference"
};
// "scale_ppm=50,angle_arcsec=20,offset_nT=5" (any subset; absent items are 0; `source=TEXT` optional).
// hh::InputError names the item that is malformed.
[[nodiscard]] ReferenceUncertainty parse_reference_uncertainty(const std::string& text);

struct CharacterizationOptions {
  double current_fraction = 0.5;  // design amplitude per axis, as a fraction of its max current...
  double field_fraction = 0.6;    // ...kept so that a pair of axes stays within this fraction of max_field_uT
  int samples_per_point = 20;
  int zero_repeats = 3;  // zero-current points at the start, middle and end (ambient drift)
};

struct CharacterizationPoint {
  Eigen::Vector3d currents_A = Eigen::Vector3d::Zero();  // as commanded (quantised): the model maps set currents
  Eigen::Vector3d mean_field_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_mean_uT = Eigen::Vector3d::Zero();  // standard error of the mean, per axis
  int samples = 0;
};

struct CoilModelFit {
  Eigen::Matrix3d matrix_uT_per_A = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d matrix_sigma_uT_per_A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d ambient_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d ambient_sigma_uT = Eigen::Vector3d::Zero();
  Eigen::Vector3d residual_rms_uT = Eigen::Vector3d::Zero();  // per field component
  std::vector<Eigen::Vector3d> residuals_uT;                  // per point
  int points = 0;
  // Statistical covariance of the 12 parameters: vec(C) row-major (9), then the ambient (3).
  Eigen::Matrix<double, 12, 12> covariance = Eigen::Matrix<double, 12, 12>::Zero();
};

// The design for a configuration: currents within every limit (axes with polarity "none" use two positive levels).
[[nodiscard]] std::vector<Eigen::Vector3d> characterization_design(const CageConfig& config,
                                                                   const CharacterizationOptions& options);
// Least squares; throws hh::InputError when the points do not determine the 12 parameters.
[[nodiscard]] CoilModelFit fit_coil_model(const std::vector<CharacterizationPoint>& points);

// The fit's covariance plus the reference's systematic error carried through the model (linearised: a
// reference reading (1 + E)·B + o makes the fit find (1 + E)·C and (1 + E)·ambient + o). Order as
// CoilModelFit::covariance.
[[nodiscard]] Eigen::Matrix<double, 12, 12> combined_coil_model_covariance(const CoilModelFit& fit,
                                                                           const ReferenceUncertainty& reference);
// The [uncertainty] statement a characterisation supports: σ of the matrix and ambient from the combined
// covariance; the supplies' gain is inside the fitted matrix (it maps set currents), so only their stated
// offset (and gain stability) carry over from `previous` (the configuration's own statement, if any).
[[nodiscard]] CageUncertainty characterized_uncertainty(const Eigen::Matrix<double, 12, 12>& covariance,
                                                        const std::optional<CageUncertainty>& previous,
                                                        std::string source);

using CharacterizationProgress =
    std::function<void(std::size_t done, std::size_t total, const CharacterizationPoint&)>;
// Drives the design through the cage (the safety owner) and samples the reference at each settled point;
// de-energises at the end.
[[nodiscard]] std::vector<CharacterizationPoint> run_characterization(Cage& cage, FieldReference& reference,
                                                                      const CharacterizationOptions& options,
                                                                      const CharacterizationProgress& progress = {});

// What `harness characterize` writes for a vector reference: the combined covariance when the reference's
// uncertainty is stated (`reference`), else the fit's alone, with a source that says which.
[[nodiscard]] CageUncertainty vector_characterization_uncertainty(
    const CoilModelFit& fit, const std::optional<ReferenceUncertainty>& reference,
    const std::optional<CageUncertainty>& previous, const std::string& reference_name, const std::string& when);

// The configuration text with its [coil] table (and [coil.ambient_model], if any) replaced by the fitted model,
// and its [uncertainty] table by `uncertainty` when given (a stale one is removed: it described the old
// matrix). `comment` goes on the lines after the table header. The result is parsed again before it is returned.
[[nodiscard]] std::string updated_cage_config_text(const std::string& original_text, const std::string& file_name,
                                                   const CoilModelFit& fit, const std::string& comment,
                                                   const std::optional<CageUncertainty>& uncertainty = std::nullopt);
// The same for a matrix and ambient given directly, with per-element σ (e.g. from a scalar characterisation).
[[nodiscard]] std::string updated_cage_config_text(const std::string& original_text, const std::string& file_name,
                                                   const Eigen::Matrix3d& matrix_uT_per_A,
                                                   const Eigen::Vector3d& ambient_uT,
                                                   const CageUncertainty& uncertainty, const std::string& comment);

}  // namespace hh::cage

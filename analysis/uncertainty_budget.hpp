// SPDX-License-Identifier: MIT
#pragma once
// Per sensor and calibration model: the uncertainty budget of the calibration (metrology::propagate_budget
// through the fit the analysis runs, on the fit set points' dwell means) and the expanded uncertainty of a
// calibrated reading. The sources: the dwell means' noise, the drift correction's residual, and — when the
// cage file states its uncertainty — the coil matrix, the ambient and the supplies' currents.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"
#include "analysis/stated_cage.hpp"
#include "analysis/temperature_coefficients.hpp"
#include "metrology/currents.hpp"

namespace hh::analysis {

// What the run says about its cage, shared by its sensors.
struct CageContext {
  std::optional<StatedCage> cage;
  metrology::CurrentChoice currents;
  std::map<int, Eigen::Vector3d> current_A;  // the current each set point's commanded field is computed from
  std::map<int, Eigen::Vector3d> commanded;  // set points whose commanded field differs from the recorded one
  // The scalar reference, when the run recorded its readings: its name and its own relative calibration σ.
  std::optional<std::string> reference_name;
  double reference_scale_sigma = 0;
};

// Reads the cage text and the read-backs; hh::InputError for a malformed [uncertainty] table.
[[nodiscard]] CageContext cage_context(const RunRecord& run);

// How the budgets are propagated ("... the common inputs by refits at ±1σ ..., Monte Carlo ..."), for the report.
[[nodiscard]] std::string propagation_description();

// A sensor's measured board temperature and its scale coefficients (both null: not measured). The fits do not
// model temperature; where it is measured the `temperature` line carries the effect of the board's change over
// the campaign: per axis a sensitivity coefficient of 1σ = √(α̂² + σ_α²) where it was estimated (the
// estimate, uncorrected, with its own uncertainty), else kUnmodelledScaleTempcoPerC.
struct SensorTemperature {
  const BoardTemperature* board = nullptr;
  const TemperatureCoefficients* coefficients = nullptr;
};
// Assumed for a sensor whose temperature is measured but whose coefficients the campaign does not determine
// (spread below kMinTempcoSpreadC): a few hundred ppm/°C, what AMR sensitivity drifts by (the realistic
// profile's population σ for the MMC5983MA, docs/simulation.md).
inline constexpr double kUnmodelledScaleTempcoPerC = 3e-4;

// Fills budget and accuracy of every ok model. A budget that cannot be propagated is left absent, with a
// warning naming the sensor and model.
void propagate_budgets(SensorAnalysis& sensor, const SensorSamples& samples, const RunRecord& run,
                       const CageContext& cage, std::vector<std::string>& warnings,
                       const SensorTemperature& temperature = {});

// The fit of one model exactly as the budgets run it (scalar models aligned to the commanded fields as they are
// scored; `full_scale`: the full model's fixed scale, 1 otherwise), for `harness plan`'s predictions.
[[nodiscard]] metrology::FitFunction budget_fit_function(Model kind, double full_scale = 1);

// The accuracy basis sentence for a sensor's claims; `uses_reference`: the calibration's magnitudes are the
// scalar reference's (full, known_magnitude in a run with one).
[[nodiscard]] metrology::AccuracyBasis accuracy_basis(const CageContext& cage, bool uses_reference = false);

}  // namespace hh::analysis

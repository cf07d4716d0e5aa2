// SPDX-License-Identifier: MIT
#pragma once
// The temperature coefficients of a sensor whose samples carry the board temperature (the MMC5983MA's
// temperature channel, read once per set point): reading = (K·B + b)·(1 + α·ΔT) + β·ΔT per axis.
//
// The channel's 0.78 °C step is coarser than the changes that matter, so the readings are smoothed first: a
// least-squares polynomial in time (kTemperatureSmoothingDegree) through the per-set-point readings of a
// slowly changing temperature recovers it between the steps. Estimated only when the smoothed temperature
// spans kMinTempcoSpreadC, and when the design does not make it a function of the field direction
// (kMaxTempcoDirectionR2): a single low-slew sweep ties the direction to time as the warm-up ties the
// temperature to it, and then anything that changes in time is taken for ΔT·B.
//
// α: from the sphere-sweep dwell means (drift removed), per axis a linear least squares of the reading on
// [B, 1, ΔT·B, ΔT] and the quadratic terms of B (so a nonlinearity that the low-slew sweep order ties to time
// is not taken for temperature); α = (coefficient of ΔT·B)·k/|k|², k the coefficient of B. σ from the
// residuals of the dwell means, so set-point systematics count, robust to their correlation in time
// (Newey–West over kTemperatureHacLags set points).
// β: from the ambient checks, against the other sensor's calibrated field: one sensor alone cannot tell a
// drift of its offset from a drift of the lab field, two sensors in one field can. The estimate is β minus the
// other sensor's own offset drift seen in this sensor's axes (assumed temperature-free; the simulation's truth
// beside it is the same difference).
#include <optional>
#include <string>

#include "analysis/diagnostics.hpp"
#include "analysis/diagnostics_math.hpp"
#include "analysis/run_analysis.hpp"
#include "analysis/sensor_samples.hpp"

namespace hh::analysis {

inline constexpr int kTemperatureSmoothingDegree = 4;
// Neighbouring set points whose residuals may correlate, in the scale fit's σ (Newey–West).
inline constexpr int kTemperatureHacLags = 20;
// The largest share of the board temperature's variance over the sweep's set points that a smooth function of
// the field direction (polynomials to degree 3) may explain: beyond it the design confounds temperature with
// direction and time, and the coefficients are "not determined". Measured (docs/simulation.md, "Temperature
// coefficients"): 20 short sweeps over the warm-up 0.001, where the σ are honest; one 600-direction low-slew
// sweep 0.16, where the errors are 1.7× the σ. The limit sits between.
inline constexpr double kMaxTempcoDirectionR2 = 0.05;

struct BoardTemperature {
  Polynomial smoothed;
  double spread_C = 0;
  std::size_t readings = 0;
};

// std::nullopt when the sensor's samples carry fewer than 10 set points' temperatures.
[[nodiscard]] std::optional<BoardTemperature> board_temperature(const std::vector<store::SampleRecord>& samples,
                                                                const RunRecord& run);

// The scale coefficients into c (c.estimated, or c.reason). `commanded`: as CageContext::commanded.
void fit_temperature_scale(TemperatureCoefficients& c, const std::optional<BoardTemperature>& temperature,
                           const SensorSamples& samples, const RunRecord& run,
                           const std::map<int, Eigen::Vector3d>& commanded);

// The offset coefficients into c (needs c.estimated and both sensors' vector calibrations). `ambient_*`: the
// mean reading at each ambient check (SensorSamples::ambient_raw) of this sensor and the reference one.
void fit_temperature_offset(TemperatureCoefficients& c, const BoardTemperature& temperature,
                            const ModelCalibration& model, const std::map<int, Eigen::Vector3d>& ambient,
                            const std::string& reference_name, const ModelCalibration& reference_model,
                            const std::map<int, Eigen::Vector3d>& reference_ambient, const RunRecord& run);

// Simulation: the truth of both into c, from the two sensors' truth details.
void temperature_truth(TemperatureCoefficients& c, const store::SensorTruth& sensor,
                       const store::SensorTruth* reference);

}  // namespace hh::analysis

// SPDX-License-Identifier: MIT
#pragma once
// A campaign's scalar reference ([campaign.reference]): the configured cage judged against its |B| per set point
// (cage::check_cage_consistency: the coil constants and axis angles the reference implies, against the cage's
// stated uncertainty), the commanded magnitudes against it, and — per sensor — the calibrated |h| against it.
// An inconsistent cage fails every sensor through the check `cage_consistency`.
#include <optional>
#include <string>
#include <vector>

#include "analysis/run_analysis.hpp"
#include "analysis/run_record.hpp"
#include "analysis/sensor_samples.hpp"
#include "analysis/uncertainty_budget.hpp"

namespace hh::analysis {

// The significance level of the consistency check: the cage fails when its χ² (6 dof) has p below it.
inline constexpr double kCageConsistencyAlpha = 0.01;

// std::nullopt when the run recorded no reference readings. A consistency check that cannot be made (no cage
// text, too few set points or directions) leaves `consistency` absent with the reason, and a warning.
[[nodiscard]] std::optional<ReferenceAnalysis> analyse_reference(const RunRecord& run, const CageContext& cage,
                                                                 std::vector<std::string>& warnings);

// The joint fit's cage against the configured one: the six differences of coil constants (ppm) and axis angles
// (arcsec) against the joint fit's own covariance plus the statement's (the stated coil matrix carried to the
// constants and angles, the supplies' stated gain on the constants, the reference's scale on all three; the
// supplies' offsets are fitted). χ² with 6 dof at `alpha`; when it fails, the findings name each constant or pair
// beyond the two-sided Bonferroni limit of the six (|z| > 3.2 at alpha = 0.01), or the largest.
[[nodiscard]] CageConsistencyResult joint_consistency(const JointCageAnalysis& joint, const CageContext& cage,
                                                      const std::string& cage_name, double reference_scale_sigma,
                                                      double alpha = kCageConsistencyAlpha);

// The check `cage_consistency` (value: χ² p; passes at p >= alpha), judged for `model`; a check that could not
// be made fails (value NaN), since the accuracy claim would rest on an unchecked cage.
[[nodiscard]] Check cage_consistency_check(const ReferenceAnalysis& reference, Model model);

// |h| − |B_reference| of the model's dwell means at the hold-out set points that have a reading (all measured
// set points but the ambient checks when there are none); std::nullopt without readings.
[[nodiscard]] std::optional<ErrorStats> score_against_reference(const ModelCalibration& model,
                                                                const SensorSamples& samples, const RunRecord& run);

}  // namespace hh::analysis

// SPDX-License-Identifier: MIT
#pragma once
// What a campaign will give before anything is energised (`harness plan`, docs/planning.md): each model's
// predicted σ of every calibration parameter and the predicted U95 of a calibrated reading, from the design
// alone — the commanded fields and currents of the fit set points, each sensor's stated noise and the cage's
// stated uncertainty. No second budget: the analysis's own fits and its own propagation
// (metrology::propagate_budget, linearised) run on synthetic noise-free dwell means of the design, raw =
// K·B + b of the sensor's nominal chip. For a fit that is the maximum-likelihood estimate under Gaussian
// noise (the vector model's least squares, the known-magnitude model's Gauss–Newton), the noise line of a
// linearised budget on noise-free data is the inverse Fisher information: the design's Cramér–Rao bound. The
// cage lines are the same first-order propagation the campaign's budget makes.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/stated_cage.hpp"
#include "metrology/accuracy.hpp"
#include "metrology/budget.hpp"
#include "vocabulary/model.hpp"
#include "vocabulary/run_words.hpp"

namespace hh::analysis {

// One planned set point as the analysis will see it.
struct DesignSetpoint {
  Eigen::Vector3d field_uT = Eigen::Vector3d::Zero();   // commanded: C·I (quantised) + ambient, cage frame
  Eigen::Vector3d current_A = Eigen::Vector3d::Zero();  // the currents it is computed from, signed
  int samples = 0;                                      // per sensor per dwell
  double time_s = 0;                                    // settle + dwell
  SetpointRole role = SetpointRole::check;
  int step = 0;  // the index of its [[step]], 0-based in file order
  StepKind step_kind = StepKind::null_field;
};

// What is stated about one sensor: the noise of one sample per axis (µT, 1σ, white) and the nominal chip
// (raw = K·B + b) the noise-free data are made of.
struct DesignSensor {
  std::string name;
  Eigen::Vector3d noise_sigma_uT = Eigen::Vector3d::Zero();
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_uT = Eigen::Vector3d::Zero();
};

struct Design {
  std::vector<DesignSetpoint> setpoints;  // in campaign order
  std::optional<StatedCage> cage;         // absent: the commanded fields stand for themselves (no cage lines)
  std::vector<DesignSensor> sensors;
  std::vector<Model> models{Model::vector, Model::known_magnitude};  // vector and/or known_magnitude
};

struct ModelPrediction {
  Model model = Model::vector;
  metrology::Budget budget;  // linearised, per source and total; sigma_total_* are the predicted σ
  // Known magnitude: σ in its symmetric gauge (metrology/symmetric_gauge.hpp), where a magnitude fit's
  // parameters are determined.
  std::optional<Eigen::Matrix3d> sigma_Kc_symmetric;
  std::optional<Eigen::Vector3d> sigma_bc_symmetric;
  metrology::ReadingAccuracy accuracy;  // over the hold-out set points (else 200 directions at the fit |B|)
};

// How much one step's fit set points are worth: the largest ratio, over the model's parameters (the
// symmetric gauge's for known_magnitude), of the predicted σ without them to the σ with them, and the same
// with every second of them left out. Infinite: the rest does not determine the model. Steps without fit set
// points have ratio 1 (they cost time, not σ).
struct StepLeverage {
  int step = 0;
  StepKind kind = StepKind::null_field;
  int setpoints = 0, fit_setpoints = 0;
  double time_s = 0;
  std::map<Model, double> sigma_ratio_without;
  std::map<Model, double> sigma_ratio_halved;
  std::map<Model, double> U95_ratio_without;
};

struct SensorPrediction {
  std::string name;
  std::vector<ModelPrediction> models;
  std::vector<StepLeverage> leverage;  // per step, in file order
};

struct DesignPrediction {
  std::vector<SensorPrediction> sensors;
  int fit_setpoints = 0, holdout_setpoints = 0;
};

// hh::InputError when the design has fewer than 5 fit set points, or the cage's currents do not make its
// commanded fields; std::invalid_argument for a negative noise or a model other than vector and
// known_magnitude. `leverage`: also the per-step ratios (a few predictions more per fitting step).
[[nodiscard]] DesignPrediction predict_design(const Design& design, bool leverage = true);

// One model's prediction for one sensor on the fit set points `fit` (indices into design.setpoints); nullopt
// when they do not determine it (too few, or not spanning three dimensions).
[[nodiscard]] std::optional<ModelPrediction> predict_model(const Design& design, const DesignSensor& sensor,
                                                           Model model, const std::vector<int>& fit);

}  // namespace hh::analysis

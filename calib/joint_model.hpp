// SPDX-License-Identifier: MIT
#pragma once
// Internal to the joint fit (calib/joint_fit.hpp): the parameter layout, the observations and the model with its
// analytic derivatives.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/joint_fit.hpp"

namespace hh::calib::joint {

// Where each block of θ lives; -1: not in the model.
struct SensorLayout {
  int base = 0;  // K row-major (9), then b (3)
  int quadratic = -1, cubic = -1, alpha = -1, beta = -1;
};

struct Layout {
  int degree = 0;   // of the ambient's Legendre polynomial
  int ambient = 6;  // a_(d, k) at ambient + 3·d + k; C's six upper-triangular entries are 0 … 5
  std::array<std::array<int, 2>, 3> offset{{{-1, -1}, {-1, -1}, {-1, -1}}};  // [axis][0 positive, 1 negative]
  int cage_size = 0;  // C, ambient, offsets: 0 … cage_size − 1
  std::vector<SensorLayout> sensors;
  int size = 0;
  [[nodiscard]] std::string name(int index, const std::vector<std::string>& sensor_names) const;
};

struct SensorTerms {
  bool quadratic = false, cubic = false, temperature = false;
};
[[nodiscard]] Layout make_layout(int degree, const std::array<std::array<bool, 2>, 3>& offsets,
                                 const std::vector<SensorTerms>& terms);

// C's upper-triangular entries in θ: (0,0) (0,1) (0,2) (1,1) (1,2) (2,2).
inline constexpr std::array<std::array<int, 2>, 6> kUpper = {{{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}}};
[[nodiscard]] Eigen::Matrix3d coil_matrix_of(const Eigen::VectorXd& theta);

struct Observation {
  int setpoint = 0;
  int channel = 0;  // 0: the reference; 1 + 3·sensor + axis
  double value = 0;
  double v_white = 0;  // the white part of its variance: σ²_w/n, or the reference's σ²
};

// The campaign as the model sees it.
struct Problem {
  std::vector<JointSetpoint> setpoints;
  Eigen::MatrixXd legendre;                  // set points x (max degree + 1)
  std::vector<Observation> observations;     // grouped by set point, in set-point order
  std::vector<std::vector<double>> delta_T;  // per sensor, per set point: T − T_ref (NaN: none)
  std::vector<int> time_order;               // set-point indices sorted by time
  int sensors = 0;
  double t_first_s = 0, t_last_s = 0;
  [[nodiscard]] int channels() const { return 1 + 3 * sensors; }
};

// Legendre polynomials P_0 … P_degree at τ = 2(t − first)/(last − first) − 1.
[[nodiscard]] Eigen::VectorXd legendre_at(double t_s, double first_s, double last_s, int degree);

// The model's prediction per observation and, when J is not null, its derivatives (observations x θ).
void evaluate(const Problem& problem, const Layout& layout, const Eigen::VectorXd& theta, Eigen::VectorXd& model,
              Eigen::MatrixXd* J);

// θ moved to a new layout: common blocks copied, new ones zero.
[[nodiscard]] Eigen::VectorXd relayout(const Eigen::VectorXd& theta, const Layout& from, const Layout& to);

}  // namespace hh::calib::joint

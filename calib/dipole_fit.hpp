// SPDX-License-Identifier: MIT
#pragma once
// The equivalent dipole of a disturbance channel, from the field it makes per ampere at two or more sensors
// of known position (the residual-dipole model of Springmann & Cutler for RAX, here per channel):
//
//   B(r) = (μ0/4π)·(3(μ·û)û − μ)/|u|³,  u = r − p,  μ0/4π = 0.1 µT·m³/(A·m²)
//
// with μ the moment per ampere (A·m²/A) and p its position (m, the body frame the sensors' positions are in).
// Six unknowns: two sensors (six field components) determine them exactly, with no residual to test the
// model; each further sensor adds three degrees of freedom to χ². The field is linear in μ for a given p, so
// the search is over p only (a grid over a box, μ by weighted least squares at each point), then
// Levenberg-Marquardt on all six from the best points. Distinct solutions that fit equally well are counted
// and listed: the model is then ambiguous in that box, and the caller says so.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hh::calib {

struct DisturbanceChannel;

struct DipoleObservation {
  std::string sensor;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();      // the sensor's position, body frame
  Eigen::Vector3d field_uT_per_A = Eigen::Vector3d::Zero();  // the channel's field per ampere there, body frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // of field_uT_per_A, (µT/A)², positive definite
};

struct DipoleSearch {
  Eigen::Vector3d min_m = Eigen::Vector3d::Constant(-0.2);  // the box the dipole is searched in (body frame)
  Eigen::Vector3d max_m = Eigen::Vector3d::Constant(0.2);
  int steps_per_axis = 11;
  double min_distance_m = 0.005;  // grid points nearer a sensor than this are skipped (the field diverges)
};

struct DipoleFit {
  Eigen::Vector3d moment_Am2_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_moment_Am2_per_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // (μ, p)
  double chi2 = 0;
  int dof = 0;                   // 3·sensors − 6
  std::optional<double> chi2_p;  // when dof > 0
  int solutions = 0;             // distinct solutions inside the box within Δχ² < 1 of the best (1: unique there)
  int iterations = 0;
  // Every distinct solution found inside the box, best first (the first is the one above): with two sensors
  // the six equations often have more than one exact root, and only a smaller box (the channel's position
  // known to a few cm from the satellite's drawings) or a third sensor tells them apart.
  struct Alternative {
    Eigen::Vector3d moment_Am2_per_A, position_m;
    double chi2;
  };
  std::vector<Alternative> alternatives;
};

// µT at offset `u_m` (m, from the dipole to the point) of a dipole of moment `moment_Am2` (A·m²).
[[nodiscard]] Eigen::Vector3d dipole_field_uT(const Eigen::Vector3d& moment_Am2, const Eigen::Vector3d& u_m);

// The field per ampere of a fitted channel in the body frame: h = Kc·raw, so Kc·mⱼ, covariance Kc·C·Kcᵀ (the
// σ of Kc, of order 1e-4 relative, left out).
[[nodiscard]] DipoleObservation observation_in_body_frame(const std::string& sensor,
                                                          const Eigen::Vector3d& position_m,
                                                          const DisturbanceChannel& channel,
                                                          const Eigen::Matrix3d& Kc);

// Throws CalibrationRefused with fewer than two sensors, sensors at one position, a covariance that is not
// positive definite, or when no solution converges inside the box.
[[nodiscard]] DipoleFit fit_dipole(const std::vector<DipoleObservation>& observations,
                                   const DipoleSearch& search = {});

}  // namespace hh::calib

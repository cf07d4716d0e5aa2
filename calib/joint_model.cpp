// SPDX-License-Identifier: MIT
#include "calib/joint_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace hh::calib::joint {
namespace {

constexpr const char* kAxis = "xyz";

std::string axis_name(int a) { return std::string(1, kAxis[a]); }

}  // namespace

std::string Layout::name(int index, const std::vector<std::string>& sensor_names) const {
  if (index < 6)
    return "the coil matrix entry C(" + axis_name(kUpper[std::size_t(index)][0]) + ", " +
           axis_name(kUpper[std::size_t(index)][1]) + ")";
  if (index < ambient + 3 * (degree + 1)) {
    const int d = (index - ambient) / 3, k = (index - ambient) % 3;
    return d == 0 ? "the ambient's " + axis_name(k) + " component"
                  : "the ambient drift's degree-" + std::to_string(d) + " term in " + axis_name(k);
  }
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s)
      if (offset[std::size_t(a)][std::size_t(s)] == index)
        return "the " + axis_name(a) + " supply's offset in its " + (s == 0 ? "positive" : "negative") + " polarity";
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const SensorLayout& l = sensors[s];
    const std::string who = "sensor " + (s < sensor_names.size() ? sensor_names[s] : std::to_string(s));
    const int i = index - l.base;
    if (i >= 0 && i < 9) return who + "'s K(" + axis_name(i / 3) + ", " + axis_name(i % 3) + ")";
    if (i >= 9 && i < 12) return who + "'s offset in " + axis_name(i - 9);
    auto in = [&](int first) { return first >= 0 && index >= first && index < first + 3; };
    if (in(l.quadratic)) return who + "'s quadratic term in " + axis_name(index - l.quadratic);
    if (in(l.cubic)) return who + "'s cubic term in " + axis_name(index - l.cubic);
    if (in(l.alpha)) return who + "'s sensitivity temperature coefficient in " + axis_name(index - l.alpha);
    if (in(l.beta)) return who + "'s offset temperature coefficient in " + axis_name(index - l.beta);
  }
  return "parameter " + std::to_string(index);
}

Layout make_layout(int degree, const std::array<std::array<bool, 2>, 3>& offsets,
                   const std::vector<SensorTerms>& terms) {
  Layout l;
  l.degree = degree;
  l.ambient = 6;
  int next = 6 + 3 * (degree + 1);
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t s = 0; s < 2; ++s)
      if (offsets[a][s]) l.offset[a][s] = next++;
  l.cage_size = next;
  for (const SensorTerms& t : terms) {
    SensorLayout s;
    s.base = next;
    next += 12;
    if (t.quadratic) s.quadratic = std::exchange(next, next + 3);
    if (t.cubic) s.cubic = std::exchange(next, next + 3);
    if (t.temperature) {
      s.alpha = std::exchange(next, next + 3);
      s.beta = std::exchange(next, next + 3);
    }
    l.sensors.push_back(s);
  }
  l.size = next;
  return l;
}

Eigen::Matrix3d coil_matrix_of(const Eigen::VectorXd& theta) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < 6; ++k) c(kUpper[k][0], kUpper[k][1]) = theta(static_cast<Eigen::Index>(k));
  return c;
}

Eigen::VectorXd legendre_at(double t_s, double first_s, double last_s, int degree) {
  const double tau = last_s > first_s ? 2 * (t_s - first_s) / (last_s - first_s) - 1 : 0.0;
  Eigen::VectorXd p(degree + 1);
  p(0) = 1;
  if (degree >= 1) p(1) = tau;
  for (int n = 1; n < degree; ++n) p(n + 1) = ((2 * n + 1) * tau * p(n) - n * p(n - 1)) / (n + 1);
  return p;
}

void evaluate(const Problem& problem, const Layout& layout, const Eigen::VectorXd& theta, Eigen::VectorXd& model,
              Eigen::MatrixXd* J) {
  const auto n_obs = static_cast<Eigen::Index>(problem.observations.size());
  model.resize(n_obs);
  if (J) J->setZero(n_obs, layout.size);
  const Eigen::Matrix3d C = coil_matrix_of(theta);
  const int nc = layout.cage_size;
  int current = -1;
  Eigen::Vector3d B = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, Eigen::Dynamic> dB(3, nc);
  for (Eigen::Index o = 0; o < n_obs; ++o) {
    const Observation& ob = problem.observations[static_cast<std::size_t>(o)];
    if (ob.setpoint != current) {
      // The field of this set point and its derivatives with respect to the cage's parameters.
      current = ob.setpoint;
      const JointSetpoint& sp = problem.setpoints[static_cast<std::size_t>(current)];
      Eigen::Vector3d I = sp.currents_A;
      std::array<int, 3> active{-1, -1, -1};
      for (std::size_t k = 0; k < 3; ++k) {
        const double i = sp.currents_A(static_cast<Eigen::Index>(k));
        if (i == 0) continue;  // an axis at zero: its output carries no offset
        const int at = layout.offset[k][i > 0 ? 0 : 1];
        if (at >= 0) {
          I(static_cast<Eigen::Index>(k)) += theta(at);
          active[k] = at;
        }
      }
      B = C * I;
      const auto p = problem.legendre.row(current);
      for (int d = 0; d <= layout.degree; ++d) B += p(d) * theta.segment<3>(layout.ambient + 3 * d);
      if (J) {
        dB.setZero();
        for (std::size_t k = 0; k < 6; ++k) dB(kUpper[k][0], static_cast<Eigen::Index>(k)) = I(kUpper[k][1]);
        for (int d = 0; d <= layout.degree; ++d)
          for (int k = 0; k < 3; ++k) dB(k, layout.ambient + 3 * d + k) = p(d);
        for (std::size_t k = 0; k < 3; ++k)
          if (active[k] >= 0) dB.col(active[k]) = C.col(static_cast<Eigen::Index>(k));
      }
    }
    if (ob.channel == 0) {
      const double m = B.norm();
      model(o) = m;
      if (J && m > 0) J->row(o).head(nc) = (B / m).transpose() * dB;
      continue;
    }
    const int s = (ob.channel - 1) / 3, i = (ob.channel - 1) % 3;
    const SensorLayout& sl = layout.sensors[static_cast<std::size_t>(s)];
    const Eigen::RowVector3d Krow = theta.segment<3>(sl.base + 3 * i).transpose();
    const double x = Krow.dot(B) + theta(sl.base + 9 + i);
    const double k2 = sl.quadratic >= 0 ? theta(sl.quadratic + i) : 0.0;
    const double k3 = sl.cubic >= 0 ? theta(sl.cubic + i) : 0.0;
    const double u = x + k2 * x * x + k3 * x * x * x;
    const double dT = sl.alpha >= 0 ? problem.delta_T[std::size_t(s)][std::size_t(current)] : 0.0;
    const double alpha = sl.alpha >= 0 ? theta(sl.alpha + i) : 0.0;
    const double beta = sl.beta >= 0 ? theta(sl.beta + i) : 0.0;
    const double f = 1 + alpha * dT;
    model(o) = u * f + beta * dT;
    if (!J) continue;
    const double D = (1 + 2 * k2 * x + 3 * k3 * x * x) * f;  // dy/dx
    auto row = J->row(o);
    row.head(nc) = D * (Krow * dB);
    for (int j = 0; j < 3; ++j) row(sl.base + 3 * i + j) = D * B(j);
    row(sl.base + 9 + i) = D;
    if (sl.quadratic >= 0) row(sl.quadratic + i) = x * x * f;
    if (sl.cubic >= 0) row(sl.cubic + i) = x * x * x * f;
    if (sl.alpha >= 0) row(sl.alpha + i) = u * dT;
    if (sl.beta >= 0) row(sl.beta + i) = dT;
  }
}

Eigen::VectorXd relayout(const Eigen::VectorXd& theta, const Layout& from, const Layout& to) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(to.size);
  out.head(6) = theta.head(6);
  const int degree = std::min(from.degree, to.degree);
  out.segment(to.ambient, 3 * (degree + 1)) = theta.segment(from.ambient, 3 * (degree + 1));
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t s = 0; s < 2; ++s)
      if (from.offset[a][s] >= 0 && to.offset[a][s] >= 0) out(to.offset[a][s]) = theta(from.offset[a][s]);
  for (std::size_t k = 0; k < to.sensors.size() && k < from.sensors.size(); ++k) {
    const SensorLayout &f = from.sensors[k], &t = to.sensors[k];
    out.segment<12>(t.base) = theta.segment<12>(f.base);
    auto copy = [&](int a, int b) {
      if (a >= 0 && b >= 0) out.segment<3>(b) = theta.segment<3>(a);
    };
    copy(f.quadratic, t.quadratic);
    copy(f.cubic, t.cubic);
    copy(f.alpha, t.alpha);
    copy(f.beta, t.beta);
  }
  return out;
}

}  // namespace hh::calib::joint

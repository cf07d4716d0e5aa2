// SPDX-License-Identifier: MIT
// The on-board disturbance fit over many seeds (Monte Carlo), against the simulated satellite's sources
// (sensors/sim/disturbance_sources.hpp): three magnetorquer rods and a current loop near the MMC5983MA and
// farther from the RM3100, each sensor seeing the field at its own position. Per seed: the campaign of
// scenarios/disturbance.toml's design (a sphere at Earth field with the channels off; at 8 cage fields each
// channel through ±max, ±max/2, back to zero after each level), each sensor fitted with
// calib::fit_vector_with_disturbances (noise given), the equivalent dipole of each channel from the two
// sensors; then a hold-out at 6 other fields with every channel at its maximum.
//
//   build/bin/bench_disturbance_figures [SEEDS=100] [ideal|realistic|weak]
//
// weak: the ideal rods at 1 % of their moment (0.002 A·m² at 0.1 A, a few tenths of a µT at the sensors), where
// the couplings are tens of σ instead of thousands.
//
// Prints, per quantity, the fraction of estimates within 2σ of the truth and the RMS z over all seeds and
// components, and the hold-out vector errors (median and 10–90 % range over seeds). What the sensors read
// here is K·B + b + white noise at the sensor's position: the cage is ideal (reference = true field) and the
// chips' further physics (non-linearity, temperature) is off, so the figures are those of the disturbance
// model alone. docs/figures.md ("On-board disturbances") holds the output.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "calib/dipole_fit.hpp"
#include "calib/disturbance_fit.hpp"
#include "calib/errors.hpp"
#include "sensors/sim/disturbance_sources.hpp"

using namespace hh;
using sensors::sim::DisturbanceKind;
using sensors::sim::DisturbanceSource;

namespace {

struct Sensor {
  const char* name;
  Eigen::Vector3d position_m;
  double noise_uT;  // per axis and sample
};

// The positions of scenarios/sim/realistic.toml; noise: RM3100 15 nT at cycle count 200 (PNI), MMC5983MA
// 0.4 mG total RMS at 100 Hz (datasheet) → 23 nT per axis.
const Sensor kSensors[] = {{"rm3100", {0.0, -0.03, 0.0}, 0.015}, {"mmc5983", {0.0, 0.03, 0.0}, 0.023}};

// Rods of 2 A·m²/A (500 turns on a 10 mm core, μ_eff 51): 0.2 A·m² at 0.1 A, the class of CubeSat torquer
// rods; 8–10 cm from the MMC5983MA (tens of µT), 13–15 cm from the RM3100. A one-turn loop of 2 cm radius
// 4 cm from the MMC5983MA at 0.5 A (a heater's return path).
std::vector<DisturbanceSource> satellite(bool realistic, double scale) {
  std::vector<DisturbanceSource> s;
  const Eigen::Vector3d positions[] = {{0.06, 0.10, 0.0}, {-0.05, 0.11, 0.02}, {0.0, 0.09, -0.06}};
  for (int k = 0; k < 3; ++k) {
    DisturbanceSource rod;
    rod.channel = std::string("i_mtq_") + "xyz"[k];
    rod.kind = DisturbanceKind::torquer_rod;
    rod.position_m = positions[k];
    rod.axis = Eigen::Vector3d::Unit(k);
    rod.turns = 500;
    rod.core_area_m2 = 7.854e-5;
    rod.effective_permeability = scale * 2.0 / (500 * 7.854e-5);
    // Remanence 1 % of the moment at 0.1 A. Realistic: the core saturates at M_s·V, permalloy M_s ≈ 6e5 A/m
    // on a 10 mm × 70 mm core (5.5e-6 m³): 3.3 A·m², so 0.2 A·m² is 0.1 % short of linear.
    rod.remanence_moment_Am2 = scale * 0.002;
    rod.saturation_moment_Am2 = realistic ? 3.3 : 0.0;
    s.push_back(rod);
  }
  DisturbanceSource loop;
  loop.channel = "i_heater";
  loop.kind = DisturbanceKind::current_loop;
  loop.position_m = Eigen::Vector3d(0.03, 0.05, 0.02);
  loop.axis = Eigen::Vector3d(1, 0, 1);
  loop.turns = scale;
  loop.radius_m = 0.02;
  s.push_back(loop);
  return s;
}

double max_current_A(const DisturbanceSource& s) { return s.kind == DisturbanceKind::current_loop ? 0.5 : 0.1; }

calib::Samples fibonacci(int n, double magnitude) {
  calib::Samples d(3, n);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1 - z * z);
    d.col(i) = magnitude * Eigen::Vector3d(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return d;
}

struct Stats {
  double z2 = 0;
  double n = 0, within = 0;
  void add(double z) {
    z2 += z * z;
    ++n;
    within += std::abs(z) < 2 ? 1 : 0;
  }
  void print(const char* what) const {
    std::printf("  %-34s within 2σ %5.1f %%   RMS z %5.2f   (%.0f components)\n", what, 100.0 * within / n,
                std::sqrt(z2 / n), n);
  }
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 100;
  const std::string profile = argc > 2 ? argv[2] : "ideal";
  const bool realistic = profile == "realistic";
  const double scale = profile == "weak" ? 0.01 : 1.0;
  const std::vector<DisturbanceSource> sources = satellite(realistic, scale);
  const auto J = static_cast<Eigen::Index>(sources.size());
  const int per_point = 10;

  // The campaign's set points: field and the currents.
  std::vector<Eigen::Vector3d> fields;
  std::vector<Eigen::VectorXd> currents;
  auto add = [&](const Eigen::Vector3d& B, const Eigen::VectorXd& i) {
    for (int k = 0; k < per_point; ++k) {
      fields.push_back(B);
      currents.push_back(i);
    }
  };
  const Eigen::VectorXd off = Eigen::VectorXd::Zero(J);
  const calib::Samples sphere = fibonacci(26, 50.0), cage = fibonacci(8, 50.0), hold = fibonacci(6, 45.0);
  for (Eigen::Index c = 0; c < sphere.cols(); ++c) add(sphere.col(c), off);
  for (Eigen::Index c = 0; c < cage.cols(); ++c)
    for (Eigen::Index j = 0; j < J; ++j)
      for (const double f : {1.0, -1.0, 0.5, -0.5}) {
        Eigen::VectorXd i = off;
        i[j] = f * max_current_A(sources[static_cast<std::size_t>(j)]);
        add(cage.col(c), i);
        add(cage.col(c), off);
      }
  const auto n = static_cast<Eigen::Index>(fields.size());
  calib::Samples B(3, n);
  Eigen::MatrixXd I(J, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    B.col(k) = fields[static_cast<std::size_t>(k)];
    I.col(k) = currents[static_cast<std::size_t>(k)];
  }
  const Eigen::MatrixXd S = calib::remanence_state(I, Eigen::VectorXd::Constant(J, 1e-6));
  Eigen::VectorXd all_max(J);
  for (Eigen::Index j = 0; j < J; ++j) all_max[j] = max_current_A(sources[static_cast<std::size_t>(j)]);

  Stats coupling, remanence, moment, position, loop_moment, loop_position;
  std::vector<double> err_off, err_corrected, err_uncorrected;
  int ambiguous = 0, dipoles = 0;
  double linearity_tests = 0, linearity_below_1pct = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::normal_distribution<double> g(0, 1);
    std::vector<calib::DisturbanceFit> fits;
    std::vector<Eigen::Matrix3d> Ks;
    double off_sum = 0, corr_sum = 0, unc_sum = 0;
    double hold_n = 0;
    for (const Sensor& sensor : kSensors) {
      // The sensor: a mild soft iron and a 2° mounting rotation, a few µT of hard iron, drawn per seed.
      Eigen::Matrix3d soft = Eigen::Matrix3d::Identity();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) soft(r, c) += (r == c ? 0.02 : 0.003) * g(rng);
      const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      const Eigen::Matrix3d K =
          soft * Eigen::AngleAxisd(2.0 * std::numbers::pi / 180 * g(rng), axis).toRotationMatrix();
      const Eigen::Vector3d b(3 * g(rng), 3 * g(rng), 3 * g(rng));
      auto read = [&](const Eigen::Vector3d& field, const Eigen::VectorXd& i, const Eigen::VectorXd& s) {
        Eigen::Vector3d total = field;
        for (Eigen::Index j = 0; j < J; ++j)
          total += sensors::sim::source_field_uT(sources[static_cast<std::size_t>(j)], sensor.position_m, i[j], s[j]);
        return Eigen::Vector3d(K * total + b + sensor.noise_uT * Eigen::Vector3d(g(rng), g(rng), g(rng)));
      };
      calib::Samples raw(3, n);
      for (Eigen::Index k = 0; k < n; ++k) raw.col(k) = read(B.col(k), I.col(k), S.col(k));
      calib::DisturbanceInput in;
      for (const auto& s : sources) in.names.push_back(s.channel);
      in.current_A = I;
      in.noise_sigma_uT = sensor.noise_uT;
      const calib::DisturbanceFit f = calib::fit_vector_with_disturbances(raw, B, in);
      for (Eigen::Index j = 0; j < J; ++j) {
        const auto& src = sources[static_cast<std::size_t>(j)];
        const auto& ch = f.channels[static_cast<std::size_t>(j)];
        const Eigen::Vector3d m_true = K * sensors::sim::source_field_per_A_uT(src, sensor.position_m);
        const Eigen::Vector3d r_true = K * sensors::sim::source_remanence_uT(src, sensor.position_m);
        for (int a = 0; a < 3; ++a) {
          coupling.add((ch.coupling_uT_per_A[a] - m_true[a]) / ch.sigma_coupling_uT_per_A[a]);
          if (ch.remanence_uT && src.kind == DisturbanceKind::torquer_rod)
            remanence.add(((*ch.remanence_uT)[a] - r_true[a]) / ch.sigma_remanence_uT[a]);
        }
        if (ch.linearity_chi2_p) {
          ++linearity_tests;
          linearity_below_1pct += *ch.linearity_chi2_p < 0.01 ? 1 : 0;
        }
      }
      // Hold-out: channels off, and every channel at its maximum (corrected and not).
      const Eigen::MatrixXd one_state = Eigen::VectorXd::Zero(J);
      for (Eigen::Index c = 0; c < hold.cols(); ++c)
        for (int k = 0; k < per_point; ++k) {
          const Eigen::Vector3d Bh = hold.col(c);
          const Eigen::Vector3d r_off = read(Bh, off, off), r_on = read(Bh, all_max, off);
          const Eigen::Vector3d h_off = f.calibration.Kc * r_off + f.calibration.bc;
          const Eigen::Vector3d h_unc = f.calibration.Kc * r_on + f.calibration.bc;
          const Eigen::Vector3d h_cor =
              f.calibration.Kc * calib::remove_disturbances(r_on, f, all_max, one_state) + f.calibration.bc;
          off_sum += (h_off - Bh).squaredNorm();
          unc_sum += (h_unc - Bh).squaredNorm();
          corr_sum += (h_cor - Bh).squaredNorm();
          ++hold_n;
        }
      fits.push_back(f);
      Ks.push_back(K);
    }
    err_off.push_back(std::sqrt(off_sum / hold_n));
    err_corrected.push_back(std::sqrt(corr_sum / hold_n));
    err_uncorrected.push_back(std::sqrt(unc_sum / hold_n));
    // The equivalent dipole of each channel from the two sensors, its position known to ±3 cm.
    for (Eigen::Index j = 0; j < J; ++j) {
      const auto& src = sources[static_cast<std::size_t>(j)];
      std::vector<calib::DipoleObservation> obs;
      for (std::size_t s = 0; s < fits.size(); ++s)
        obs.push_back(calib::observation_in_body_frame(kSensors[s].name, kSensors[s].position_m,
                                                       fits[s].channels[static_cast<std::size_t>(j)],
                                                       fits[s].calibration.Kc));
      calib::DipoleSearch box;
      box.min_m = src.position_m - Eigen::Vector3d::Constant(0.03);
      box.max_m = src.position_m + Eigen::Vector3d::Constant(0.03);
      try {
        const calib::DipoleFit d = calib::fit_dipole(obs, box);
        ++dipoles;
        ambiguous += d.solutions > 1 ? 1 : 0;
        const Eigen::Vector3d m_true =
            (src.kind == DisturbanceKind::torquer_rod ? sensors::sim::rod_moment_per_A(src)
                                                      : src.turns * std::numbers::pi * src.radius_m * src.radius_m) *
            src.axis.normalized();
        const bool rod = src.kind == DisturbanceKind::torquer_rod;
        for (int a = 0; a < 3; ++a) {
          (rod ? moment : loop_moment).add((d.moment_Am2_per_A[a] - m_true[a]) / d.sigma_moment_Am2_per_A[a]);
          (rod ? position : loop_position).add((d.position_m[a] - src.position_m[a]) / d.sigma_position_m[a]);
        }
        if (!rod && seed == 1)
          std::printf(
              "  seed 1 loop: moment %.3e %.3e %.3e (true %.3e %.3e %.3e) A·m²/A, position %.4f %.4f %.4f m\n",
              d.moment_Am2_per_A.x(), d.moment_Am2_per_A.y(), d.moment_Am2_per_A.z(), m_true.x(), m_true.y(),
              m_true.z(), d.position_m.x(), d.position_m.y(), d.position_m.z());
      } catch (const calib::CalibrationRefused& e) {
        std::printf("  seed %d channel %s: dipole refused: %s\n", seed, src.channel.c_str(), e.what());
      }
    }
  }
  std::printf("On-board disturbances, %d seeds, profile %s (rods %s, %.3g A·m² at 0.1 A, remanence 1 %% of it):\n",
              seeds, profile.c_str(), realistic ? "saturating at 3.3 A·m²" : "linear", 0.2 * scale);
  coupling.print("coupling m (3 rods + loop, 2 sensors)");
  remanence.print("remanence r (3 rods, 2 sensors)");
  moment.print("dipole moment (3 rods)");
  position.print("dipole position (3 rods)");
  loop_moment.print("loop as a dipole: moment");
  loop_position.print("loop as a dipole: position");
  std::printf("  dipole fits %d, ambiguous within the ±3 cm box %d\n", dipoles, ambiguous);
  std::printf("  linearity p < 0.01 in %.1f %% of %.0f tests (1 %% expected of a linear truth)\n",
              100.0 * linearity_below_1pct / std::max(1.0, linearity_tests), linearity_tests);
  auto show = [](const char* what, const std::vector<double>& v) {
    std::printf("  hold-out vector error RMS, %-24s median %.4f µT (10–90 %%: %.4f–%.4f)\n", what, percentile(v, 0.5),
                percentile(v, 0.1), percentile(v, 0.9));
  };
  show("channels off:", err_off);
  show("all at max, corrected:", err_corrected);
  show("all at max, uncorrected:", err_uncorrected);
  std::vector<double> ratio;
  for (std::size_t k = 0; k < err_off.size(); ++k) ratio.push_back(err_corrected[k] / err_off[k]);
  std::printf("  corrected / off: median %.3f (10–90 %%: %.3f–%.3f)\n", percentile(ratio, 0.5),
              percentile(ratio, 0.1), percentile(ratio, 0.9));
  return 0;
}

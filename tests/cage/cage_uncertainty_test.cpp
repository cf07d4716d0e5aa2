// SPDX-License-Identifier: MIT
// The cage's stated uncertainty: both forms of the matrix's figure, the supplies' current, the covariances,
// the refusals (file:line and key), and the table as characterisation writes it.
#include "cage/cage_uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "common/errors.hpp"
#include "common/file_text.hpp"
#include "tests/cage/sim_fixture.hpp"

using namespace hh::cage;
using Catch::Matchers::Contains;

namespace {

std::string example_text() { return hh::read_text_file(test::example_path("sim.toml")); }

// The example with its [uncertainty] table replaced by `table` (empty: none).
std::string with_uncertainty(const std::string& table) {
  std::string text = example_text();
  const auto begin = text.find("[uncertainty]");
  REQUIRE(begin != std::string::npos);
  const auto end = text.find("\n[", begin + 1);
  return text.substr(0, begin) + table + text.substr(end + 1);
}

std::string refusal(const std::string& table) {
  try {
    (void)test::config_from(with_uncertainty(table), "cage.toml");
  } catch (const hh::InputError& e) {
    return e.what();
  }
  FAIL("accepted: " << table);
  return {};
}

const std::string base = "ambient_sigma_uT = [0.1, 0.2, 0.3]\nsource = \"certificate 17\"\n";

}  // namespace

TEST_CASE("the examples state their uncertainty, a cage may state none", "[cage][uncertainty]") {
  const CageConfig sim = test::example_config();
  REQUIRE(sim.uncertainty);
  const CageUncertainty& u = *sim.uncertainty;
  CHECK(u.matrix_relative_sigma == Eigen::Vector3d::Constant(0.003));
  // σ(C(k, j)) = r·|C(:, j)|: the relative figure is per coil axis.
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k)
      CHECK(u.matrix_sigma_uT_per_A(k, j) == Approx(0.003 * sim.coil_matrix_uT_per_A.col(j).norm()));
  CHECK(u.current_gain_sigma_relative == Eigen::Vector3d::Constant(2e-4));
  CHECK(u.current_polarity_offset_sigma_A == Eigen::Vector3d::Constant(5e-4));
  CHECK_THAT(u.where, Contains("sim.toml:"));

  const CageConfig lab = load_cage_config(test::example_path("lab-rtu.toml"));
  REQUIRE(lab.uncertainty);
  CHECK(lab.uncertainty->matrix_sigma_uT_per_A.maxCoeff() == 0.03);
  CHECK_FALSE(lab.uncertainty->matrix_relative_sigma);
  CHECK(lab.uncertainty->current_offset_sigma_A == Eigen::Vector3d::Constant(0.003));

  CHECK_FALSE(test::config_from(with_uncertainty("")).uncertainty);
}

TEST_CASE("the covariances of the coil matrix, the ambient and the commanded field", "[cage][uncertainty]") {
  const CageConfig c = test::config_from(
      with_uncertainty("[uncertainty]\nmatrix_sigma_uT_per_A = [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9]]\n"
                       "current_gain_sigma_relative = [1e-3, 0, 0]\ncurrent_offset_sigma_A = 0.002\n" +
                       base + "\n"));
  const CageUncertainty& u = *c.uncertainty;
  const auto cm = u.coil_matrix_covariance();
  CHECK(cm(0, 0) == Approx(0.01));
  CHECK(cm(1, 1) == Approx(0.04));  // row-major: C(0, 1)
  CHECK(cm(3, 3) == Approx(0.16));  // C(1, 0)
  CHECK(cm(8, 8) == Approx(0.81));
  CHECK((cm - Eigen::Matrix<double, 9, 9>(cm.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0);
  CHECK(u.ambient_covariance().diagonal().isApprox(Eigen::Vector3d(0.01, 0.04, 0.09)));

  // One axis driven: var B(k) = σ²(k, 0)·I² + Σ_j C(k, j)²·var I(j) + σ²_A(k), var I = (g·I)² + o².
  const Eigen::Vector3d i(2.0, 0, 0);
  const Eigen::Vector3d var_i(std::pow(1e-3 * 2.0, 2) + 0.002 * 0.002, 0.002 * 0.002, 0.002 * 0.002);
  CHECK(u.current_variance_A2(i).isApprox(var_i));
  const Eigen::Matrix3d& cm3 = c.coil_matrix_uT_per_A;
  const Eigen::Matrix3d fc = u.field_covariance_uT2(cm3, i);
  for (int k = 0; k < 3; ++k)
    CHECK(fc(k, k) == Approx(std::pow(u.matrix_sigma_uT_per_A(k, 0) * 2, 2) +
                             (cm3.row(k).array().square() * var_i.transpose().array()).sum() +
                             std::pow(u.ambient_sigma_uT(k), 2)));
  // A current's error is one error along its column: correlated between the field components.
  CHECK(fc(0, 1) == Approx((cm3.row(0).array() * cm3.row(1).array() * var_i.transpose().array()).sum()));
  // With no current, only the ambient and the supplies' offsets remain.
  const Eigen::Matrix3d zero = u.field_covariance_uT2(c.coil_matrix_uT_per_A, Eigen::Vector3d::Zero());
  CHECK(zero(2, 2) == Approx(0.09 + (c.coil_matrix_uT_per_A.row(2).array().square() * 4e-6).sum()));
}

TEST_CASE("the negative polarity's own offset adds to the variance of negative currents only",
          "[cage][uncertainty]") {
  const CageConfig c = test::config_from(
      with_uncertainty("[uncertainty]\nmatrix_relative_sigma = 0.001\ncurrent_offset_sigma_A = 0.002\n"
                       "current_polarity_offset_sigma_A = [0.001, 0, 0.003]\n" +
                       base + "\n"));
  const CageUncertainty& u = *c.uncertainty;
  CHECK(u.current_polarity_offset_sigma_A == Eigen::Vector3d(0.001, 0, 0.003));
  const Eigen::Vector3d var = u.current_variance_A2({-1.0, -1.0, 1.0});
  CHECK(var(0) == Approx(4e-6 + 1e-6));  // negative: o² + p²
  CHECK(var(1) == Approx(4e-6));         // negative, p = 0
  CHECK(var(2) == Approx(4e-6));         // positive: o² alone
  CHECK_THAT(
      refusal("[uncertainty]\nmatrix_relative_sigma = 0.001\ncurrent_polarity_offset_sigma_A = -1e-3\n" + base),
      Contains("uncertainty.current_polarity_offset_sigma_A"));
}

TEST_CASE("a malformed [uncertainty] is refused with file, line and key", "[cage][uncertainty]") {
  CHECK_THAT(refusal("[uncertainty]\n" + base), Contains("give either matrix_sigma_uT_per_A"));
  CHECK_THAT(
      refusal("[uncertainty]\nmatrix_relative_sigma = 0.001\nmatrix_sigma_uT_per_A = [[0,0,0],[0,0,0],[0,0,0]]\n" +
              base),
      Contains("key 'uncertainty.matrix_relative_sigma'"));
  CHECK_THAT(refusal("[uncertainty]\nmatrix_relative_sigma = -0.001\n" + base), Contains(">= 0, got -0.001"));
  CHECK_THAT(refusal("[uncertainty]\nmatrix_relative_sigma = 0.5\n" + base), Contains("not a percentage"));
  CHECK_THAT(refusal("[uncertainty]\nmatrix_relative_sigma = [0.001, 0.002]\n" + base),
             Contains("matrix_relative_sigma"));
  CHECK_THAT(refusal("[uncertainty]\nmatrix_sigma_uT_per_A = [[0.1, 0.1, 0.1], [0.1, 0.1, 0.1]]\n" + base),
             Contains("must be 3 rows"));
  CHECK_THAT(
      refusal("[uncertainty]\nmatrix_sigma_uT_per_A = [[0.1, 0.1, 0.1], [0.1, -1, 0.1], [0.1, 0.1, 0.1]]\n" + base),
      Contains("uncertainty.matrix_sigma_uT_per_A"));
  CHECK_THAT(refusal("[uncertainty]\nmatrix_relative_sigma = 0.001\nsource = \"x\"\n"),
             Contains("uncertainty.ambient_sigma_uT"));
  CHECK_THAT(refusal("[uncertainty]\nmatrix_relative_sigma = 0.001\nambient_sigma_uT = [0.1, 0.1, 0.1]\n"),
             Contains("uncertainty.source"));
  CHECK_THAT(
      refusal("[uncertainty]\nmatrix_relative_sigma = 0.001\nambient_sigma_uT = [0.1, 0.1, 0.1]\nsource = \" \"\n"),
      Contains("what the statement rests on"));
  CHECK_THAT(refusal("[uncertainty]\nmatrix_relative_sigma = 0.001\ncurrent_gain_sigma_relative = 0.5\n" + base),
             Contains("not a percentage"));
  CHECK_THAT(refusal("[uncertainty]\nmatrix_relative_sigma = 0.001\ncurrent_offset_sigma_A = \"1 mA\"\n" + base),
             Contains("current_offset_sigma_A"));
  const std::string typo = "[uncertainty]\nmatrix_relative_sigma = 0.001\nambient_sigma = [0.1, 0.1, 0.1]\n" + base;
  const std::string message = refusal(typo);
  CHECK_THAT(message, Contains("ambient_sigma"));
  // file:line of the offending key
  const std::string text = with_uncertainty(typo);
  const auto line =
      1 + std::count(text.begin(), text.begin() + static_cast<long>(text.find("ambient_sigma =")), '\n');
  CHECK_THAT(message, Contains("cage.toml:" + std::to_string(line)));
}

TEST_CASE("the written table reads back", "[cage][uncertainty]") {
  CageUncertainty u;
  u.matrix_sigma_uT_per_A << 0.0123, 0.0011, 0.0012, 0.0013, 0.0144, 0.0015, 0.0016, 0.0017, 0.0155;
  u.ambient_sigma_uT = Eigen::Vector3d(0.004, 0.005, 0.006);
  u.current_offset_sigma_A = Eigen::Vector3d(0.001, 0.002, 0.003);
  u.current_polarity_offset_sigma_A = Eigen::Vector3d(0.0004, 0.0005, 0.0006);
  u.source = "characterisation \"A\" \\ run 3";
  const std::string table = cage_uncertainty_toml(u, "two\nlines");
  CHECK_THAT(table, Contains("[uncertainty]\n# two\n# lines\n"));
  const CageConfig c = test::config_from(with_uncertainty(table + "\n"));
  REQUIRE(c.uncertainty);
  CHECK(c.uncertainty->matrix_sigma_uT_per_A.isApprox(u.matrix_sigma_uT_per_A, 1e-9));
  CHECK(c.uncertainty->ambient_sigma_uT.isApprox(u.ambient_sigma_uT, 1e-9));
  CHECK(c.uncertainty->current_offset_sigma_A.isApprox(u.current_offset_sigma_A, 1e-9));
  CHECK(c.uncertainty->current_polarity_offset_sigma_A.isApprox(u.current_polarity_offset_sigma_A, 1e-9));
  CHECK(c.uncertainty->current_gain_sigma_relative == Eigen::Vector3d::Zero());
  CHECK(c.uncertainty->source == u.source);
}

// SPDX-License-Identifier: MIT
// The on-board disturbance model by hand: harness calibrate --disturbance-columns for samples that carry the
// satellite's telemetry currents, harness apply with those columns, and the exported C header's apply function
// taking the currents, compiled by the system C compiler and checked against harness apply.
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "calib/disturbance_fit.hpp"
#include "csv_rows.hpp"
#include "run_process.hpp"
#include "synthetic.hpp"

using namespace hh::calib::test;
using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::run_process;
using hh::test::TempDir;

namespace {

const char* const kChannels[] = {"i_mtq_x", "i_mtq_y", "i_mtq_z"};
const Eigen::Vector3d kCoupling[] = {{40.0, -12.0, 7.0}, {-5.0, 25.0, 3.0}, {2.0, 1.5, -60.0}};  // µT/A
const Eigen::Vector3d kRemanence[] = {{0.8, -0.3, 0.2}, {0.0, 0.4, 0.1}, {-0.2, 0.1, 1.1}};      // µT
const Eigen::Vector3d kBias(3.0, -2.0, 1.0);
constexpr double kSigma = 0.05;

struct Data {
  hh::calib::Samples B, raw;
  Eigen::MatrixXd current_A;
};

// A sphere with the channels off, then each channel stepped through ±0.2, ±0.1 A at 8 fields, back to zero
// after each level (the steps of scenarios/disturbance.toml), as a telemetry log gives them.
Data make_data(std::uint64_t seed) {
  std::vector<Eigen::Vector3d> B;
  std::vector<Eigen::Vector3d> I;
  const hh::calib::Samples sphere = 50.0 * fibonacci_directions(60);
  for (Eigen::Index c = 0; c < sphere.cols(); ++c) {
    B.push_back(sphere.col(c));
    I.push_back(Eigen::Vector3d::Zero());
  }
  const hh::calib::Samples cage = 50.0 * fibonacci_directions(8);
  for (Eigen::Index c = 0; c < cage.cols(); ++c)
    for (int j = 0; j < 3; ++j)
      for (const double level : {0.2, -0.2, 0.1, -0.1})
        for (const double on : {1.0, 0.0}) {
          Eigen::Vector3d i = Eigen::Vector3d::Zero();
          i[j] = on * level;
          for (int k = 0; k < 2; ++k) {
            B.push_back(cage.col(c));
            I.push_back(i);
          }
        }
  Data d;
  const auto n = static_cast<Eigen::Index>(B.size());
  d.B.resize(3, n);
  d.current_A.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    d.B.col(i) = B[static_cast<std::size_t>(i)];
    d.current_A.col(i) = I[static_cast<std::size_t>(i)];
  }
  const Eigen::MatrixXd s = hh::calib::remanence_state(d.current_A, Eigen::VectorXd::Constant(3, 1e-9));
  d.raw = (mounted_K() * d.B).colwise() + kBias;
  for (int j = 0; j < 3; ++j) d.raw += kCoupling[j] * d.current_A.row(j) + kRemanence[j] * s.row(j);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, kSigma);
  for (Eigen::Index i = 0; i < d.raw.size(); ++i) d.raw.data()[i] += g(rng);
  return d;
}

std::string csv_of(const Data& d, bool reference, const std::string& names = "i_mtq_x,i_mtq_y,i_mtq_z") {
  std::string s = "x,y,z" + std::string(reference ? ",bx,by,bz," : ",") + names + "\n";
  for (Eigen::Index i = 0; i < d.raw.cols(); ++i) {
    s += fmt::format("{:.17g},{:.17g},{:.17g}", d.raw(0, i), d.raw(1, i), d.raw(2, i));
    if (reference) s += fmt::format(",{:.17g},{:.17g},{:.17g}", d.B(0, i), d.B(1, i), d.B(2, i));
    s += fmt::format(",{:.17g},{:.17g},{:.17g}\n", d.current_A(0, i), d.current_A(1, i), d.current_A(2, i));
  }
  return s;
}

const std::vector<std::string> kFit = {"calibrate",
                                       "-",
                                       "--model",
                                       "vector",
                                       "--reference-columns",
                                       "bx,by,bz",
                                       "--disturbance-columns",
                                       "i_mtq_x,i_mtq_y,i_mtq_z"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& more) {
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

// RMS of |h − B| over the rows of an apply output.
double vector_error_rms(const std::string& applied, const hh::calib::Samples& B) {
  const auto rows = hh::test::csv_rows(applied, true);
  REQUIRE(rows.size() == static_cast<std::size_t>(B.cols()));
  double sum = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    sum += (Eigen::Vector3d(rows[i][0], rows[i][1], rows[i][2]) - B.col(static_cast<Eigen::Index>(i))).squaredNorm();
  return std::sqrt(sum / static_cast<double>(rows.size()));
}

}  // namespace

TEST_CASE("calibrate --disturbance-columns fits each channel's coupling and remanence with σ",
          "[calib][cli][disturbance]") {
  const Data d = make_data(11);
  const auto r = run_harness(with(kFit, {"--noise-sigma", "0.05", "--json"}), csv_of(d, true));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["model"] == "vector");
  CHECK(j["disturbance_columns"] == nlohmann::json::array({"i_mtq_x", "i_mtq_y", "i_mtq_z"}));
  CHECK(j["noise_given"] == true);
  CHECK(j["noise_sigma_uT"] == Approx(kSigma));
  for (int c = 0; c < 3; ++c) {
    const auto& ch = j["disturbances"][kChannels[c]];
    for (int a = 0; a < 3; ++a) {
      // One seed: within 5σ (the σ themselves are checked against 1000 draws in test_calib).
      CHECK(std::abs(ch["coupling_uT_per_A"][a].get<double>() - kCoupling[c][a]) < 5 * ch["sigma"][a].get<double>());
      CHECK(std::abs(ch["remanence_uT"][a].get<double>() - kRemanence[c][a]) <
            5 * ch["sigma_remanence_uT"][a].get<double>());
      CHECK(ch["field_at_max_uT"][a].get<double>() ==
            Approx(0.2 * ch["coupling_uT_per_A"][a].get<double>()).epsilon(1e-12));
    }
    CHECK(ch["max_current_A"] == Approx(0.2));
    CHECK(ch["zero_tolerance_A"] == Approx(0.002));
    CHECK(ch["linearity_dof"] == 6);
    CHECK(ch["linearity_chi2_p"].is_number());
    CHECK(ch["sigma"][0].get<double>() > 0);
  }
  CHECK(j["chi2_p"].is_number());
  CHECK(j["Kc"].size() == 3);

  // The summary names every channel.
  const auto summary = run_harness(kFit, csv_of(d, true));
  REQUIRE(summary.exit_code == 0);
  CHECK_THAT(summary.out, Contains("On-board disturbances") && Contains("i_mtq_y") && Contains("the residual"));
}

TEST_CASE("apply with the disturbance columns removes the coupling; the C header does the same",
          "[calib][cli][disturbance]") {
  TempDir dir;
  const Data d = make_data(12);
  const auto cal = run_harness(with(kFit, {"--json"}), csv_of(d, true));
  REQUIRE(cal.exit_code == 0);
  const std::string cal_file = dir.write("cal.json", cal.out);
  const Data fresh = make_data(13);  // new samples: a flight log with the same currents
  const std::string log = csv_of(fresh, false);
  const auto applied = run_harness({"apply", cal_file, "-", "--sigma"}, log);
  INFO(applied.err);
  REQUIRE(applied.exit_code == 0);
  // Corrected: the vector error is the noise through Kc (≈ √3·0.05 µT); a calibration without the channels
  // (the same samples, currents ignored) leaves tens of µT where they are on.
  const double corrected = vector_error_rms(applied.out, fresh.B);
  CHECK(corrected < 0.12);
  const auto plain = run_harness({"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--json"},
                                 csv_of(d, true));
  const std::string plain_file = dir.write("plain.json", plain.out);
  const double uncorrected = vector_error_rms(run_harness({"apply", plain_file, "-"}, log).out, fresh.B);
  CHECK(uncorrected > 20 * corrected);
  CHECK_THAT(applied.out, Contains("sigma_magnitude"));

  // Renamed columns in the log; the count must match.
  const std::string renamed = csv_of(fresh, false, "a,b,c");
  CHECK(run_harness({"apply", cal_file, "-", "--disturbance-columns", "a,b,c"}, renamed).out ==
        run_harness({"apply", cal_file, "-"}, log).out);
  const auto short_list = run_harness({"apply", cal_file, "-", "--disturbance-columns", "a,b"}, renamed);
  CHECK(short_list.exit_code == 2);
  CHECK_THAT(short_list.err, Contains("3 channels") && Contains("i_mtq_x,i_mtq_y,i_mtq_z"));
  const auto missing = run_harness({"apply", cal_file, "-"}, renamed);
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Contains("missing column 'i_mtq_x'"));
  CHECK(run_harness({"apply", plain_file, "-", "--disturbance-columns", "a,b,c"}, renamed).exit_code == 2);

  // The JSON export keeps the terms: apply gives the same numbers from it.
  const auto exported = run_harness({"calibration", "export", cal_file, "--format", "json"});
  REQUIRE(exported.exit_code == 0);
  const std::string e_file = dir.write("export.json", exported.out);
  CHECK(run_harness({"apply", e_file, "-"}, log).out == run_harness({"apply", cal_file, "-"}, log).out);
  const auto csv_export = run_harness({"calibration", "export", cal_file, "--format", "csv"});
  CHECK_THAT(csv_export.out, Contains("m,1,i_mtq_x,") && Contains("r,3,i_mtq_z,") && Contains("zero_A,,i_mtq_y,"));

  // The C header: apply takes the currents and a remanence state; checked against harness apply.
  const auto header = run_harness(
      {"calibration", "export", cal_file, "--format", "c", "--name", "cal", "--out", dir.path() + "/cal.h"});
  REQUIRE(header.exit_code == 0);
  const std::string program = dir.write("main.c", R"(#include <stdio.h>
#include "cal.h"
int main(void) {
  double r[3], i[CAL_DISTURBANCE_CHANNELS], h[3];
  float rf[3], fi[CAL_DISTURBANCE_CHANNELS], hf[3];
  cal_state s = {{0}}, sf = {{0}};
  int k;
  while (scanf("%lf,%lf,%lf,%lf,%lf,%lf", &r[0], &r[1], &r[2], &i[0], &i[1], &i[2]) == 6) {
    for (k = 0; k < 3; ++k) {
      rf[k] = (float)r[k];
      fi[k] = (float)i[k];
    }
    cal_apply(r, i, &s, h);
    cal_apply_f(rf, fi, &sf, hf);
    printf("%.17g,%.17g,%.17g,%.9g,%.9g,%.9g\n", h[0], h[1], h[2], hf[0], hf[1], hf[2]);
  }
  return 0;
}
)");
  const auto cc = run_process({"/usr/bin/cc", "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-o",
                               dir.path() + "/apply_c", program});
  INFO(cc.err);
  REQUIRE(cc.exit_code == 0);
  const auto c = run_process({dir.path() + "/apply_c"}, log.substr(log.find('\n') + 1));
  REQUIRE(c.exit_code == 0);
  const auto c_rows = hh::test::csv_rows(c.out, false);
  const auto apply_rows = hh::test::csv_rows(run_harness({"apply", cal_file, "-"}, log).out, true);
  REQUIRE(c_rows.size() == apply_rows.size());
  double worst_d = 0, worst_f = 0;
  for (std::size_t k = 0; k < c_rows.size(); ++k)
    for (std::size_t a = 0; a < 3; ++a) {
      worst_d = std::max(worst_d, std::abs(c_rows[k][a] - apply_rows[k][a]) / 50.0);
      worst_f = std::max(worst_f, std::abs(c_rows[k][3 + a] - apply_rows[k][a]) / 50.0);
    }
  CHECK(worst_d < 1e-12);
  CHECK(worst_f < 2e-6);
  CHECK_THAT(run_process({"/bin/cat", dir.path() + "/cal.h"}).out,
             Contains("cal_state* state") && Contains("i_mtq_x, i_mtq_y, i_mtq_z"));
}

TEST_CASE("calibrate --given-calibration: the couplings alone, K and b from a channels-off calibration",
          "[calib][cli][disturbance]") {
  TempDir dir;
  const Data d = make_data(15);
  // The sphere's 60 rows come first, before any channel was on: a channels-off calibration.
  Data off = d;
  off.B = d.B.leftCols(60);
  off.raw = d.raw.leftCols(60);
  off.current_A = d.current_A.leftCols(60);
  const auto plain = run_harness({"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--json"},
                                 csv_of(off, true));
  REQUIRE(plain.exit_code == 0);
  const std::string off_file = dir.write("off.json", plain.out);
  const auto r =
      run_harness(with(kFit, {"--given-calibration", off_file, "--noise-sigma", "0.05", "--json"}), csv_of(d, true));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["calibration_given"] == true);
  const auto given_Kc = nlohmann::json::parse(plain.out)["Kc"];
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 3; ++c)  // Kc → K = Kc⁻¹ → Kc again: to rounding
      CHECK(j["Kc"][row][c].get<double>() == Approx(given_Kc[row][c].get<double>()).margin(1e-14));
  for (int c = 0; c < 3; ++c) {
    const auto& ch = j["disturbances"][kChannels[c]];
    for (int a = 0; a < 3; ++a)  // the σ leave out the given calibration's: its errors add, hence 8σ here
      CHECK(std::abs(ch["coupling_uT_per_A"][a].get<double>() - kCoupling[c][a]) < 8 * ch["sigma"][a].get<double>());
  }
  const auto lone = run_harness(
      {"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--given-calibration", off_file},
      csv_of(d, true));
  CHECK(lone.exit_code == 2);
  CHECK_THAT(lone.err, Contains("--given-calibration needs --disturbance-columns"));
  const auto missing = run_harness(with(kFit, {"--given-calibration", dir.path() + "/none.json"}), csv_of(d, true));
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Contains("none.json"));
}

TEST_CASE("calibrate --disturbance-columns: bad columns and options are refused, naming them",
          "[calib][cli][disturbance]") {
  const Data d = make_data(14);
  const std::string csv = csv_of(d, true);
  auto refused = [&](const std::vector<std::string>& args, const std::string& input, int code,
                     const std::string& says) {
    const auto r = run_harness(args, input);
    INFO(r.err);
    CHECK(r.exit_code == code);
    CHECK_THAT(r.err, Contains(says));
  };
  refused({"calibrate", "-", "--disturbance-columns", "i_mtq_x"}, csv, 2, "needs --model vector");
  refused(with(kFit, {"--robust"}), csv, 2, "does not go with");
  refused({"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--zero-current", "0.01"}, csv,
          2, "--zero-current needs --disturbance-columns");
  refused({"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--disturbance-columns",
           "i_mtq_x,i_mtq_x"},
          csv, 2, "named twice");
  std::string many;
  for (int k = 0; k < 17; ++k) many += (k ? ",c" : "c") + std::to_string(k);
  refused({"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--disturbance-columns", many},
          csv, 2, "at most 16");
  refused({"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--disturbance-columns",
           "i_mtq_x,i_nope"},
          csv, 2, "missing column 'i_nope'");
  refused({"calibrate", "-", "--model", "vector", "--reference-columns", "bx,by,bz", "--disturbance-columns", "x"},
          csv, 2, "asked for twice");
  // A current that is text, or not finite, names the line and the column.
  std::string text = csv;
  const auto second_line = text.find('\n') + 1;
  const auto third = text.find('\n', second_line);
  text[third - 1] = 'A';  // the last field of data line 1 (line 2): i_mtq_z
  refused(kFit, text, 2, ":2");
  refused(kFit, text, 2, "i_mtq_z");
  std::string nan = csv.substr(0, third - 1);
  nan += "nan";
  nan += csv.substr(third);
  refused(kFit, nan, 3, "i_mtq_z");
  // A channel that never carries current is not determined: exit 3, named.
  Data zero = d;
  zero.current_A.row(1).setZero();
  refused(kFit, csv_of(zero, true), 3, "i_mtq_y is zero in every sample");
}

TEST_CASE("calibration export: channel names from the calibration file stay text in the C header",
          "[calib][cli][disturbance]") {
  TempDir dir;
  const Data d = make_data(16);
  const auto cal = run_harness(with(kFit, {"--json"}), csv_of(d, true));
  REQUIRE(cal.exit_code == 0);
  // A channel name is a column name: it may hold "*/", which raw in a comment would end it and compile the rest.
  const std::string hostile =
      "x*/ int injected = 1; /* ?"
      "?/";  // "??/" a trigraph in C
  auto renamed = [&](const std::string& name) {
    nlohmann::json j = nlohmann::json::parse(cal.out);
    j["disturbance_columns"][0] = name;
    j["disturbances"][name] = j["disturbances"]["i_mtq_x"];
    if (name != "i_mtq_x") j["disturbances"].erase("i_mtq_x");
    return j.dump();
  };
  const std::string file = dir.write("hostile.json", renamed(hostile));
  const std::string header = dir.path() + "/cal.h";
  const auto r = run_harness({"calibration", "export", file, "--format", "c", "--name", "cal", "--out", header});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string text = run_process({"/bin/cat", header}).out;
  CHECK_THAT(text, Contains("x*\\/ int injected = 1; /\\* \\?\\?/"));
  const std::string program = dir.write("use.c", R"(#include "cal.h"
int use(void);
int use(void) {
  const double r[3] = {1, 2, 3}, i[CAL_DISTURBANCE_CHANNELS] = {0.1, 0, 0};
  double h[3];
  cal_state s = {{0}};
  cal_apply(r, i, &s, h);
  return (int)h[0];
}
)");
  const std::string object = dir.path() + "/use.o";
  const auto cc = run_process(
      {"/usr/bin/cc", "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O0", "-c", "-o", object, program});
  INFO(cc.err);
  REQUIRE(cc.exit_code == 0);
  const auto nm = run_process({"/usr/bin/nm", object});
  REQUIRE(nm.exit_code == 0);
  CHECK_THAT(nm.out, !Contains("injected"));
  // The CSV export writes the name as a field: the reader refuses a name no CSV column can have.
  for (const std::string bad : {"a,b", "line\nbreak", "quote\"d", "", " padded"}) {
    const auto refused =
        run_harness({"calibration", "export", dir.write("bad.json", renamed(bad)), "--format", "csv"});
    INFO(bad);
    CHECK(refused.exit_code == 2);
    CHECK_THAT(refused.err, Contains("disturbance_columns") && Contains("not a column name"));
  }
  nlohmann::json twice = nlohmann::json::parse(cal.out);
  twice["disturbance_columns"][1] = "i_mtq_x";
  const auto dup = run_harness({"calibration", "export", dir.write("twice.json", twice.dump()), "--format", "c"});
  CHECK(dup.exit_code == 2);
  CHECK_THAT(dup.err, Contains("named twice"));
}

// SPDX-License-Identifier: MIT
// SGP4 against Vallado's published verification output (tests/scenarios/independent/tcppver.out: his C++ code's
// states over SGP4-VER.TLE, printed to 10 µm and 1 µm/s), and the behaviours the theory defines: deep space and
// resonance by period, the error codes, a stateless propagation. The comparison with python-sgp4 at full
// precision is sgp4_against_python (independent/sgp4_against_python.py).
#include "scenarios/sgp4.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "scenarios/tle.hpp"

using namespace hh::scenarios;

namespace {

const std::string kIndependent = std::string(HARNESS_SOURCE_DIR) + "/tests/scenarios/independent/";

struct VerificationCase {
  Tle tle;
  double start = 0, stop = 0, step = 0;
};

// SGP4-VER.TLE's cases; the three Vallado edited by hand (33333, 33334, 33335) have their checksums recomputed.
std::vector<VerificationCase> verification_cases() {
  std::ifstream in(kIndependent + "SGP4-VER.TLE");
  REQUIRE(in);
  std::vector<VerificationCase> out;
  std::string line, line1;
  while (std::getline(in, line)) {
    if (line.rfind("1 ", 0) == 0) line1 = line.substr(0, 69);
    if (line.rfind("2 ", 0) != 0) continue;
    std::string l1 = line1, l2 = line.substr(0, 69);
    l1[68] = static_cast<char>('0' + tle_checksum(l1));
    l2[68] = static_cast<char>('0' + tle_checksum(l2));
    VerificationCase c;
    c.tle = parse_tle(l1, l2, "SGP4-VER.TLE");
    std::istringstream span(line.substr(69));
    span >> c.start >> c.stop >> c.step;
    out.push_back(c);
  }
  return out;
}

struct PublishedState {
  double t_min;
  double r[3], v[3];
};

// tcppver.out: "NNNNN xx" opens a case; each line then starts with t, r (km), v (km/s).
std::vector<std::vector<PublishedState>> published_states() {
  std::ifstream in(kIndependent + "tcppver.out");
  REQUIRE(in);
  std::vector<std::vector<PublishedState>> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string first, second;
    words >> first >> second;
    if (second == "xx") {
      out.emplace_back();
      continue;
    }
    if (first.empty()) continue;
    PublishedState s{};
    std::istringstream fields(line);
    fields >> s.t_min >> s.r[0] >> s.r[1] >> s.r[2] >> s.v[0] >> s.v[1] >> s.v[2];
    out.back().push_back(s);
  }
  return out;
}

// The times Vallado's verification program visits for a case: 0, start, start + step, ... ≤ stop, then stop.
std::vector<double> visited(const VerificationCase& c) {
  std::vector<double> t{0.0};
  double x = c.start;
  for (; x <= c.stop; x += c.step)
    if (!(x == 0.0 && c.start == 0.0)) t.push_back(x);
  if (x - c.stop < c.step - 1e-6) t.push_back(c.stop);
  return t;
}

}  // namespace

TEST_CASE("SGP4 reproduces Vallado's verification output to 1 mm and 1 µm/s, errors where it reports them",
          "[sgp4][independent]") {
  const auto cases = verification_cases();
  const auto published = published_states();
  REQUIRE(cases.size() == 33);
  REQUIRE(published.size() == 33);
  double worst_r_km = 0, worst_v_km_s = 0;
  int states = 0;
  std::vector<int> errors;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Sgp4 sgp4(cases[i].tle);
    std::size_t row = 0;
    for (const double t : visited(cases[i])) {
      const Sgp4State s = sgp4.at(t);
      if (s.error != Sgp4Error::none) {
        errors.push_back(static_cast<int>(s.error));
        break;  // the verification program stops a case at its first error
      }
      INFO("case " << cases[i].tle.satellite_number << " at " << t << " min");
      REQUIRE(row < published[i].size());
      const PublishedState& p = published[i][row++];
      CHECK(p.t_min == Approx(t).margin(1e-8));
      for (int k = 0; k < 3; ++k) {
        worst_r_km = std::max(worst_r_km, std::abs(s.position_teme_km[k] - p.r[k]));
        worst_v_km_s = std::max(worst_v_km_s, std::abs(s.velocity_teme_km_s[k] - p.v[k]));
      }
      ++states;
    }
    // Every published state was visited (33334 publishes its error line, with no state, instead).
    if (cases[i].tle.satellite_number != 33334) CHECK(row == published[i].size());
  }
  INFO("max |dr| " << worst_r_km * 1e6 << " mm, max |dv| " << worst_v_km_s * 1e9 << " µm/s over " << states);
  std::size_t rows = 0;
  for (const auto& p : published) rows += p.size();
  CHECK(states == static_cast<int>(rows) - 1);  // all but 33334's error line
  CHECK(worst_r_km < 1e-6);
  CHECK(worst_v_km_s < 1e-9);
  // The error codes the reference reports over the set, in file order (python-sgp4's own test lists the same):
  // 22312 and 28350 lose their eccentricity to drag, 28872 and 29141 decay, 33333's semi-latus rectum goes
  // negative, 33334's perturbed eccentricity leaves [0, 1], 20413 decays 1844345 min after its epoch.
  CHECK(errors == std::vector<int>{1, 1, 6, 6, 4, 3, 6});
}

TEST_CASE("SDP4 by period: lunar-solar terms from 225 min, resonance for 12 h eccentric and 24 h orbits", "[sgp4]") {
  int deep = 0;
  for (const auto& c : verification_cases()) {
    const Sgp4 s(c.tle);
    const double period_min = 1440.0 / c.tle.mean_motion_rev_day;
    // The period of Brouwer's mean motion decides; Kozai's is within a fraction of a percent of it.
    if (period_min > 226) CHECK(s.deep_space());
    if (period_min < 224) CHECK_FALSE(s.deep_space());
    deep += s.deep_space();
  }
  CHECK(deep == 24);
}

TEST_CASE("SGP4 is stateless: a time gives the same state whatever was asked before", "[sgp4]") {
  // MOLNIYA 2-14, half-day resonant: its integrator steps 720 min from the epoch.
  const Tle molniya = parse_tle("1 08195U 75081A   06176.33215444  .00000099  00000-0  11873-3 0   813",
                                "2 08195  64.1586 279.0717 6877146 264.7651  20.2257  2.00491383225656");
  const Sgp4 s(molniya);
  const Sgp4State late = s.at(2880);
  (void)s.at(-1440);
  (void)s.at(100);
  const Sgp4State again = s.at(2880);
  CHECK(again.position_teme_km == late.position_teme_km);
  CHECK(again.velocity_teme_km_s == late.velocity_teme_km_s);
  CHECK(s.deep_space());
}

TEST_CASE("a decayed satellite reports error 6 with the state below the surface; errors 1-4 give no state",
          "[sgp4]") {
  // MINOTAUR R/B, perigee -51 km: SGP4-VER's "lost in 50 minutes".
  const Tle minotaur = parse_tle("1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534",
                                 "2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708");
  const Sgp4 s(minotaur);
  CHECK(s.at(50).error == Sgp4Error::none);
  const Sgp4State decayed = s.at(55);
  CHECK(decayed.error == Sgp4Error::decayed);
  CHECK(decayed.position_teme_km.norm() < 6378.135);
  CHECK(describe(Sgp4Error::decayed) == "the radius is below one Earth radius: the satellite has decayed");
  const Sgp4State gone = s.at(6000);
  CHECK(gone.error == Sgp4Error::mean_eccentricity);
  CHECK(std::isnan(gone.position_teme_km.x()));
}

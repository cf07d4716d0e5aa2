// SPDX-License-Identifier: MIT
// The warning that names the noise component dominating a channel's dwell means (issue 23), on joint campaigns
// simulated from a known truth (tests/calib/joint_synthetic.hpp): a constant per dwell that dominates, one
// correlated over neighbouring set points (a drift), and white noise alone, which warns of nothing.
#include <catch2/catch.hpp>

#include "analysis/joint_calibration.hpp"
#include "joint_synthetic.hpp"

using namespace hh;
using namespace hh::calib;
using namespace hh::calib::test;
using Catch::Matchers::Contains;

namespace {

JointResult fitted(const JointTruth& t, std::uint64_t seed) {
  JointOptions o = joint_options_for(t);
  o.drift_degree = 2;
  o.quadratic = o.cubic = o.temperature = TermChoice::omitted;
  const JointCampaign c = make_joint_campaign(t, JointDesign{}, seed);
  return fit_joint(c.setpoints, c.sensors, o);
}

}  // namespace

TEST_CASE("the noise warning names a constant per dwell where it dominates, and nothing where the white does",
          "[analysis][noise]") {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    INFO("seed " << seed);
    // White noise 15 nT per sample, 10 samples: 4.7 nT per dwell mean; a 10 nT constant per dwell on top.
    JointTruth t = default_joint_truth(seed, 1);
    t.sensors[0].noise_uT = 0.015;
    t.sensors[0].per_dwell_uT = 0.010;
    const JointResult dwell = fitted(t, 100 + seed);
    for (const auto& n : dwell.sensors[0].noise) CHECK(n.dominant() == "per_dwell");
    const auto w = analysis::noise_warning("rm3100", dwell.sensors[0].noise, 0);
    REQUIRE(w);
    CHECK_THAT(*w, Contains("rm3100: noise: the largest component of its dwell means' noise is a constant per "
                            "dwell (component per_dwell) on x, y, z"));
    CHECK_THAT(*w, Contains("set mains_Hz"));
    CHECK_THAT(*w, !Contains("component drift"));
    // With the mains given, the advice is not to give it.
    CHECK_THAT(*analysis::noise_warning("rm3100", dwell.sensors[0].noise, 50), !Contains("set mains_Hz"));

    // The same constant, correlated 0.8 from one set point to the next: a drift.
    t.sensors[0].per_dwell_correlation = 0.8;
    const JointResult slow = fitted(t, 200 + seed);
    const auto d = analysis::noise_warning("rm3100", slow.sensors[0].noise, 0);
    REQUIRE(d);
    CHECK_THAT(*d, Contains("a slow drift from set point to set point (component drift) on x, y, z"));

    // White noise alone: every axis white, no warning; the reference's |B| (white too) neither.
    t.sensors[0].per_dwell_uT = 0;
    t.sensors[0].per_dwell_correlation = 0;
    const JointResult white = fitted(t, 300 + seed);
    for (const auto& n : white.sensors[0].noise) CHECK(n.dominant() == "white");
    CHECK_FALSE(analysis::noise_warning("rm3100", white.sensors[0].noise, 0));
    CHECK_FALSE(analysis::noise_warning("the scalar reference", std::span(&white.cage.reference_noise, 1), 0));
  }
  // The reference's |B| is one channel, named as such.
  NoiseComponents r;
  r.white_mean_uT = 1e-4;
  r.per_dwell_uT = 1e-3;
  const auto w = analysis::noise_warning("the scalar reference", std::span(&r, 1), 50);
  REQUIRE(w);
  CHECK_THAT(*w, Contains("a constant per dwell (component per_dwell) on |B|: 1 nT per dwell mean against the white "
                          "noise's 0.1 nT"));
}

// SPDX-License-Identifier: MIT
#pragma once
// SGP4, the propagator NORAD's two-line element sets are made for: position and velocity in TEME (the true
// equator, mean equinox frame of date) at a time from the elements' epoch.
//
// Written here from the published equations: Hoots & Roehrich, "Models for Propagation of NORAD Element Sets",
// Spacetrack Report #3 (1980), and Vallado, Crawford, Hujsak & Kelso, "Revisiting Spacetrack Report #3",
// AIAA 2006-6753 (2006), whose corrected and unified form of SGP4 and SDP4 this follows in its "improved"
// operation mode, with the WGS72 constants of their reference code. Orbits of period ≥ 225 min take the
// deep-space terms (SDP4): lunar and solar long-period periodics and secular rates, and for the 12-hour
// (Molniya-like) and 24-hour (geosynchronous) resonances the integration of the resonant mean motion.
// Checked against python-sgp4 and Vallado's verification set (tests/scenarios/independent/).
//
// Units, as the theory is written: Earth radii (WGS72, 6378.135 km) and minutes inside; km and km/s out.
#include <limits>
#include <string_view>

#include <Eigen/Core>

#include "scenarios/sgp4_terms.hpp"
#include "scenarios/tle.hpp"

namespace hh::scenarios {

// Why a propagation has no valid state, numbered as Vallado's reference (and python-sgp4) number them.
enum class Sgp4Error {
  none = 0,
  mean_eccentricity = 1,       // the mean eccentricity left [-0.001, 1): drag has taken the orbit apart
  mean_motion = 2,             // the mean motion fell to or below zero
  perturbed_eccentricity = 3,  // deep space: the eccentricity with the lunar-solar periodics is outside [0, 1]
  semi_latus_rectum = 4,       // the semi-latus rectum is negative
  decayed = 6,                 // the radius is below one Earth radius: the satellite has decayed
};
[[nodiscard]] std::string_view describe(Sgp4Error error);

struct Sgp4State {
  Sgp4Error error = Sgp4Error::none;
  // Not a number for errors 1 to 4; for error 6 (decayed) the state SGP4 computed, below the surface.
  Eigen::Vector3d position_teme_km = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d velocity_teme_km_s = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

class Sgp4 {
 public:
  // Initialises the theory from the element set (Vallado's sgp4init): never fails; an element set that cannot
  // be propagated reports it in the error of every state.
  explicit Sgp4(const Tle& tle);

  // The state `minutes_since_epoch` after (negative: before) the epoch. Stateless: the same time always gives
  // the same state, whatever was asked before (the resonance integration restarts at the epoch each time).
  [[nodiscard]] Sgp4State at(double minutes_since_epoch) const;

  // Period ≥ 225 min: SDP4's deep-space terms apply.
  [[nodiscard]] bool deep_space() const { return deep_; }
  [[nodiscard]] const Tle& tle() const { return tle_; }
  // Greenwich mean sidereal time at the epoch (rad), which the resonance terms are referred to.
  [[nodiscard]] double gmst_at_epoch_rad() const { return near_.gmst_at_epoch_rad; }

 private:
  Tle tle_;
  sgp4_detail::MeanElements elements_;
  sgp4_detail::NearEarthTerms near_;
  bool deep_ = false;
  sgp4_detail::DeepSpaceTerms deep_terms_;
};

}  // namespace hh::scenarios

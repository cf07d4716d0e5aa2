// SPDX-License-Identifier: MIT
#pragma once
// Where a sensor's error lives on the sphere of directions. Two pieces per sensor:
//  - sphere3d-NAME: a rotatable 3D view (a small canvas viewer of the report's own, sphere_viewer_script())
//    of the raw and calibrated sphere-sweep samples with the fitted ellipsoid (raw) and sphere (calibrated);
//    samples are decimated to at most kSphereViewPoints per kind, and the page says so.
//  - direction-error-NAME: the hold-out error of each hold-out set point over the direction of its commanded
//    field, in Lambert's azimuthal equal-area projection, one disc per hemisphere (an inline SVG: prints as
//    drawn, needs no script).
#include <string>

#include <Eigen/Core>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

inline constexpr std::size_t kSphereViewPoints = 900;

struct EqualAreaPoint {
  bool upper = true;    // z ≥ 0: the disc centred on +z; else the one centred on −z
  double x = 0, y = 0;  // in the disc of radius √2 (the equator)
};

// Lambert azimuthal equal-area projection of a direction about +z (upper) or −z (lower hemisphere):
// r = 2·sin(θ/2) with θ the angle from the hemisphere's pole. The lower disc is seen from below, mirrored in
// x so that the two discs join along the equator as the two halves of a globe laid open. Throws
// std::invalid_argument for a zero or non-finite vector.
[[nodiscard]] EqualAreaPoint lambert_equal_area(const Eigen::Vector3d& direction);

[[nodiscard]] std::string sphere3d_section(const analysis::SensorAnalysis& a, const analysis::RunRecord& record);
[[nodiscard]] std::string direction_error_section(const analysis::SensorAnalysis& a,
                                                  const analysis::RunRecord& record);

// The viewer: one <script> for the whole page, drawing every canvas.sphere3d from its JSON data block
// (reports/sphere_viewer.js, compiled in).
[[nodiscard]] std::string sphere_viewer_script();

}  // namespace hh::reports

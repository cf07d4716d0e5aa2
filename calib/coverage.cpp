// SPDX-License-Identifier: MIT
#include "calib/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <string>

#include <Eigen/LU>
#include <libqhullcpp/Qhull.h>
#include <libqhullcpp/QhullError.h>
#include <libqhullcpp/QhullLinkedList.h>
#include <libqhullcpp/QhullPoint.h>
#include <libqhullcpp/QhullVertex.h>
#include <libqhullcpp/QhullVertexSet.h>

#include "calib/errors.hpp"

namespace hh::calib {

namespace {

// The vertices of the hull of the points (columns [first, first + count) of `points`).
Samples hull_vertices(const Samples& points, Eigen::Index first, Eigen::Index count) {
  orgQhull::Qhull qhull;
  qhull.runQhull("", 3, static_cast<int>(count), points.data() + 3 * first, kQhullOptions);
  Samples out(3, qhull.vertexCount());
  Eigen::Index k = 0;
  for (const orgQhull::QhullVertex& v : qhull.vertexList()) {
    const double* c = v.point().coordinates();
    out.col(k++) << c[0], c[1], c[2];
  }
  return out;
}

double volume_of(const Samples& points) {
  orgQhull::Qhull qhull;
  // Samples is column-major 3 x N: exactly Qhull's packed x,y,z layout, so no copy is made here.
  qhull.runQhull("", 3, static_cast<int>(points.cols()), points.data(), kQhullOptions);
  return qhull.volume();
}

}  // namespace

double hull_volume(const Samples& points) {
  if (points.cols() < 4) throw CalibrationRefused("coverage: a hull needs at least 4 samples");
  try {
    if (points.cols() < kSplitHullAbove) return volume_of(points);
    // The hull of a union is the hull of the union of the parts' hull vertices: hull each half on its own
    // thread, then the (few) vertices together. The same exact hull, in about half the time on two cores.
    const Eigen::Index half = points.cols() / 2;
    auto later = std::async(std::launch::async, [&] { return hull_vertices(points, half, points.cols() - half); });
    const Samples a = hull_vertices(points, 0, half);
    const Samples b = later.get();
    Samples both(3, a.cols() + b.cols());
    both << a, b;
    return volume_of(both);
  } catch (const orgQhull::QhullError& e) {
    // Qhull's message is its first line; the rest is a dump of its options and state (kilobytes of it for
    // values near 1e150), of no use to the user.
    std::string what = e.what();
    what = what.substr(0, std::min(what.find('\n'), std::size_t{200}));
    throw CalibrationRefused("coverage: Qhull could not build the hull (samples flat or degenerate): " + what);
  }
}

double coverage_factor(double raw_hull_volume, const Eigen::Matrix3d& Kc, double H0) {
  const double sphere = 4.0 / 3.0 * M_PI * H0 * H0 * H0;
  return std::abs(Kc.determinant()) * raw_hull_volume / sphere;
}

}  // namespace hh::calib

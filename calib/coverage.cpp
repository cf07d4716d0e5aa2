#include "calib/coverage.hpp"

#include <cmath>

#include <Eigen/LU>
#include <libqhullcpp/Qhull.h>
#include <libqhullcpp/QhullError.h>

#include "calib/errors.hpp"

namespace hh::calib {

double hull_volume(const Samples& points) {
  if (points.cols() < 4) throw CalibrationRefused("coverage: a hull needs at least 4 samples");
  try {
    orgQhull::Qhull qhull;
    // Samples is column-major 3 x N: exactly Qhull's packed x,y,z layout, so no copy is made here.
    qhull.runQhull("", 3, static_cast<int>(points.cols()), points.data(), kQhullOptions);
    return qhull.volume();
  } catch (const orgQhull::QhullError& e) {
    throw CalibrationRefused(std::string("coverage: Qhull could not build the hull (samples flat or degenerate): ") +
                             e.what());
  }
}

double coverage_factor(double raw_hull_volume, const Eigen::Matrix3d& Kc, double H0) {
  const double sphere = 4.0 / 3.0 * M_PI * H0 * H0 * H0;
  return std::abs(Kc.determinant()) * raw_hull_volume / sphere;
}

}  // namespace hh::calib

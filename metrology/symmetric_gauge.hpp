// SPDX-License-Identifier: MIT
#pragma once
// A magnitude-only calibration is defined up to a rotation: h and Q·h give the same |h|. Its natural gauge is
// the symmetric one, Kc = (AᵀA)^½ for any A = Q·Kc, with bc = Kc·A⁻¹·c (the chip K, b: Kc = (K·Kᵀ)^−½,
// bc = −Kc·b), where estimate and truth can be compared without the alignment rotation's own error.
#include "metrology/parameters.hpp"

namespace hh::metrology {

// (A, c) → ((AᵀA)^½, (AᵀA)^½·A⁻¹·c). Throws std::invalid_argument for a singular A.
[[nodiscard]] FitParams symmetric_gauge(const FitParams& scored);

// The covariance of symmetric_gauge(scored) from the covariance of `scored`, by linearisation (central
// differences of the map, relative step 1e-7).
[[nodiscard]] Matrix12d symmetric_gauge_covariance(const FitParams& scored, const Matrix12d& covariance);

}  // namespace hh::metrology

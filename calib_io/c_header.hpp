// SPDX-License-Identifier: MIT
#pragma once
// A calibration as a self-contained C99 header for flight software: the constants, their 1σ in comments,
// units and provenance, and one static inline function per precision applying it to a raw sample.
#include <string>

#include "calib_io/calibration_file.hpp"

namespace hh::calib_io {

// `ident` must be a C identifier (checked by the caller); `exported_utc` is written into the provenance.
[[nodiscard]] std::string c_header(const LoadedCalibration& c, const std::string& ident,
                                   const std::string& exported_utc);

// quantity,row,column,value,sigma,unit — one row per number, rows and columns 1-based.
[[nodiscard]] std::string export_csv(const LoadedCalibration& c);

}  // namespace hh::calib_io

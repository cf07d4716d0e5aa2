// SPDX-License-Identifier: MIT
#pragma once
// What is wrong with a samples CSV, and where: the file, the 1-based line (0 for the file as a whole) and the
// column at fault (empty when none is). The message reads "FILE:LINE: column 'NAME': what".
#include <cstddef>
#include <string>
#include <utility>

#include "calib/errors.hpp"
#include "common/errors.hpp"

namespace hh::calib_io {

struct CsvLocation {
  std::string file;
  std::size_t line = 0;
  std::string column;
};

[[nodiscard]] std::string located(const CsvLocation& where, const std::string& what);

// Malformed input (exit 2): unreadable file, no header, a missing or repeated column, a short row, text or
// an out-of-range number where a number belongs.
struct CsvError : InputError {
  CsvError(CsvLocation where, const std::string& what)
      : InputError(located(where, what)), location(std::move(where)) {}
  // The message as given (it names the column itself).
  struct Verbatim {};
  CsvError(CsvLocation where, const std::string& message, Verbatim)
      : InputError(message), location(std::move(where)) {}
  CsvLocation location;
};

// A well-formed row holding nan or inf (exit 3, as every other datum that cannot determine a calibration).
struct NonFiniteValue : calib::CalibrationRefused {
  NonFiniteValue(CsvLocation where, const std::string& what)
      : calib::CalibrationRefused(located(where, what)), location(std::move(where)) {}
  CsvLocation location;
};

}  // namespace hh::calib_io

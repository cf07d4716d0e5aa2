// SPDX-License-Identifier: MIT
#include "calib_io/csv_error.hpp"

#include <fmt/format.h>

namespace hh::calib_io {

std::string located(const CsvLocation& where, const std::string& what) {
  const std::string line = where.line > 0 ? fmt::format(":{}", where.line) : std::string();
  const std::string column = where.column.empty() ? std::string() : fmt::format("column '{}': ", where.column);
  return fmt::format("{}{}: {}{}", where.file, line, column, what);
}

}  // namespace hh::calib_io

// SPDX-License-Identifier: MIT
#pragma once
// The numbers of a CSV text that `harness apply` or a compiled C program printed, row by row (the CLI tests
// compare them).
#include <sstream>
#include <string>
#include <vector>

namespace hh::test {

inline std::vector<std::vector<double>> csv_rows(const std::string& csv, bool skip_header = true) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  if (skip_header) std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace hh::test

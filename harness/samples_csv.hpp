#pragma once
// Reading magnetometer samples from CSV: a header row naming columns x, y, z (µT; any order, any case;
// other columns ignored), '#' comment lines and blank lines skipped, "-" for standard input. Parsing with
// fast_float on the whole file in memory: no stream extraction per field.
#include <cstddef>
#include <string>
#include <vector>

#include "calib/types.hpp"

namespace hh::cli {

struct SampleTable {
  calib::Samples raw;  // 3 x N, µT, in file order
  std::string source;  // file name, or "stdin"
};

// Reads the named columns (default x, y, z). Throws hh::InputError "FILE:LINE: ..." (exit 2) for a missing
// file, a missing column, a short row or text in a number field, and hh::calib::CalibrationRefused
// "FILE:LINE: ..." (exit 3) for a non-finite value.
[[nodiscard]] SampleTable read_samples_csv(const std::string& path,
                                           const std::vector<std::string>& columns = {"x", "y", "z"});

// The whole content of a file, or of standard input for "-". Throws hh::InputError.
[[nodiscard]] std::string read_all(const std::string& path);

}  // namespace hh::cli

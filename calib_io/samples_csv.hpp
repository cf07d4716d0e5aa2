// SPDX-License-Identifier: MIT
#pragma once
// Reading magnetometer samples from CSV: a header row naming the columns (any order, any case, other columns
// ignored), '#' comment lines and blank lines skipped, a UTF-8 byte-order mark skipped, "-" for standard
// input. Parsed with fast_float on the whole file in memory: no stream extraction per field.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/types.hpp"
#include "calib_io/row_selection.hpp"

namespace hh::calib_io {

// The most disturbance-current columns one table holds (a satellite's telemetry channels worth modelling).
inline constexpr std::size_t kMaxDisturbanceColumns = 16;

// Which columns to read. Names are matched without regard to case.
struct ColumnSpec {
  // The raw x, y, z (µT). Empty: "x,y,z", or "x_uT,y_uT,z_uT" when the header has no "x" but has those
  // (the samples.csv of `harness export`).
  std::vector<std::string> raw;
  std::optional<std::string> magnitude;    // each row's known |B| (µT)
  std::vector<std::string> reference;      // each row's reference vector (µT): empty or three names
  std::optional<std::string> temperature;  // °C
  std::vector<std::string> disturbance;    // each row's disturbance currents (A), at most kMaxDisturbanceColumns
  RowChoice rows;                          // by the text columns `sensor` and `flags` (row_selection.hpp)
};

struct SampleTable {
  calib::Samples raw;                            // 3 x N, µT, in file order
  Eigen::VectorXd magnitude_uT;                  // N, or empty
  calib::Samples reference_uT;                   // 3 x N, or no columns
  Eigen::VectorXd temperature_C;                 // N, or empty
  Eigen::MatrixXd current_A;                     // disturbance channels x N (rows in ColumnSpec::disturbance order)
  std::vector<std::string> disturbance_columns;  // their names
  std::vector<std::string> raw_columns;          // the names read for x, y, z
  std::string source;                            // file name, or "stdin"
  std::optional<std::string> sensor;             // the sensor whose rows these are, when the file names it
  std::size_t other_sensor_rows = 0;             // rows of other sensors left out
  std::size_t flagged_rows = 0;                  // rows left out for their flags
};

// Throws CsvError (exit 2) for a missing file, a missing or repeated column, a short row, text or an
// out-of-range number in a number field; NonFiniteValue (exit 3) for nan or inf. Both name file, line and
// column.
[[nodiscard]] SampleTable read_samples_csv(const std::string& path, const ColumnSpec& columns = {});

// "a,b,c" → {"a", "b", "c"} (spaces around names dropped); CsvError naming `option` unless `count` names.
[[nodiscard]] std::vector<std::string> split_column_list(const std::string& list, std::size_t count,
                                                         const std::string& option);

// The same for a list of 1..max_count distinct names.
[[nodiscard]] std::vector<std::string> split_column_names(const std::string& list, std::size_t max_count,
                                                          const std::string& option);

}  // namespace hh::calib_io

// SPDX-License-Identifier: MIT
#pragma once
// `harness export DIR --csv OUTDIR`: the run store as plain CSV tables that pandas (read_csv) and MATLAB
// (readtable) load directly: one header row, one row per record, RFC 4180 quoting where text needs it.
#include <filesystem>
#include <vector>

#include "analysis/run_record.hpp"

namespace hh::reports {

// Writes setpoints.csv, samples.csv, readbacks.csv, events.csv, metadata.csv and, for a simulated run,
// true_fields.csv and truth.csv into `out_dir` (created if needed). Returns the files written.
std::vector<std::filesystem::path> export_csv(const analysis::RunRecord& run, const std::filesystem::path& out_dir);

// One CSV field: quoted (with doubled quotes) when it holds a comma, quote or line break.
[[nodiscard]] std::string csv_field(const std::string& text);

}  // namespace hh::reports

// SPDX-License-Identifier: MIT
#pragma once
// Writes DIR/results.json and DIR/report.html for an analysed run.
#include <filesystem>

#include "analysis/run_analysis.hpp"

namespace hh::reports {

struct WrittenReports {
  std::filesystem::path results_json, report_html;
  analysis::RunAnalysis analysis;
};

// Into the run's own directory (analysis.record.dir). Both files are written atomically (temporary file +
// rename) so a reader never sees half a report.
WrittenReports write_reports(analysis::RunAnalysis analysis);
// Loads and analyses DIR (hh::InputError when it holds no run store), then writes both files.
WrittenReports write_reports(const std::filesystem::path& run_dir);

}  // namespace hh::reports

#pragma once
// Regenerates DIR/results.json and DIR/report.html from DIR/run.sqlite.
#include <filesystem>

#include "reports/analysis.hpp"

namespace hh::reports {

struct WrittenReports {
  std::filesystem::path results_json, report_html;
  RunAnalysis analysis;
};

// Writes both files atomically (temporary file + rename) so a reader never sees half a report.
WrittenReports write_reports(const std::filesystem::path& run_dir);

}  // namespace hh::reports

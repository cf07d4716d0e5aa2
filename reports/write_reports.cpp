// SPDX-License-Identifier: MIT
#include "reports/write_reports.hpp"

#include <fstream>

#include <fmt/format.h>

#include "analysis/analyse.hpp"
#include "reports/html_report.hpp"
#include "reports/results_json.hpp"

namespace hh::reports {
namespace {
void write_atomically(const std::filesystem::path& file, const std::string& content) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    if (!out) throw std::runtime_error(fmt::format("{}: cannot write", tmp.string()));
  }
  std::filesystem::rename(tmp, file);
}
}  // namespace

WrittenReports write_reports(analysis::RunAnalysis analysis) {
  WrittenReports out;
  out.results_json = analysis.record.dir / "results.json";
  out.report_html = analysis.record.dir / "report.html";
  write_atomically(out.results_json, results_json(analysis).dump(2) + "\n");
  write_atomically(out.report_html, html_report(analysis));
  out.analysis = std::move(analysis);
  return out;
}

WrittenReports write_reports(const std::filesystem::path& run_dir) {
  return write_reports(analysis::analyse(analysis::load_run(run_dir)));
}

}  // namespace hh::reports

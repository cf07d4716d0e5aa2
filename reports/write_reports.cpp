#include "reports/write_reports.hpp"

#include <fstream>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "reports/html_report.hpp"
#include "reports/results_json.hpp"
#include "store/run_store.hpp"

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

WrittenReports write_reports(const std::filesystem::path& run_dir) {
  const store::RunStore store = store::RunStore::open(run_dir);
  WrittenReports out;
  out.analysis = analyse(store);
  out.results_json = run_dir / "results.json";
  out.report_html = run_dir / "report.html";
  write_atomically(out.results_json, results_json(out.analysis).dump(2) + "\n");
  write_atomically(out.report_html, html_report(out.analysis, store));
  return out;
}

}  // namespace hh::reports

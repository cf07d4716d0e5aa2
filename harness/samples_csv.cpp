#include "harness/samples_csv.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include "calib/errors.hpp"
#include "common/errors.hpp"

namespace hh::cli {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string header_name(std::string_view field) {
  field = trim(field);
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"') field = field.substr(1, field.size() - 2);
  std::string name(trim(field));
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  return name;
}

bool skipped(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

}  // namespace

std::string read_all(const std::string& path) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  std::string data;
  char buffer[1 << 16];
  std::size_t got;
  while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0) data.append(buffer, got);
  const bool failed = std::ferror(f) != 0;
  if (f != stdin) std::fclose(f);
  if (failed) throw InputError(fmt::format("{}: read error", path));
  return data;
}

SampleTable read_samples_csv(const std::string& path, const std::vector<std::string>& columns) {
  if (columns.size() != 3) throw std::invalid_argument("read_samples_csv reads exactly three columns");
  SampleTable table;
  table.source = path == "-" ? "stdin" : path;
  const std::string data = read_all(path);
  const std::string_view text(data);

  std::size_t pos = 0, line_no = 0;
  auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    const std::size_t end = text.find('\n', pos);
    line = text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    pos = end == std::string_view::npos ? text.size() : end + 1;
    ++line_no;
    return true;
  };

  // Header: the first line that is neither blank nor a comment.
  std::string_view line;
  bool have_header = false;
  while (next_line(line))
    if (!skipped(line)) {
      have_header = true;
      break;
    }
  if (!have_header)
    throw InputError(fmt::format("{}: no header row (expected a line naming the columns {})", table.source,
                                 fmt::join(columns, ", ")));
  std::vector<std::string> names;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    names.push_back(header_name(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  std::vector<std::size_t> index;
  for (const auto& wanted : columns) {
    const auto count = std::count(names.begin(), names.end(), wanted);
    if (count == 0)
      throw InputError(fmt::format("{}:{}: missing column '{}' (header has: {})", table.source, line_no, wanted,
                                   fmt::join(names, ", ")));
    if (count > 1) throw InputError(fmt::format("{}:{}: column '{}' appears twice", table.source, line_no, wanted));
    index.push_back(static_cast<std::size_t>(std::find(names.begin(), names.end(), wanted) - names.begin()));
  }
  const std::size_t needed = *std::max_element(index.begin(), index.end()) + 1;

  std::vector<double> values;
  values.reserve(3 * (text.size() / 24 + 1));
  std::vector<std::string_view> fields(needed);
  const std::size_t n_columns = columns.size();
  std::vector<double> row(n_columns);
  while (next_line(line)) {
    if (skipped(line)) continue;
    // Split only as far as the last needed column.
    std::size_t start = 0, got = 0;
    while (got < needed) {
      const std::size_t comma = line.find(',', start);
      fields[got++] = line.substr(start, comma == std::string_view::npos ? comma : comma - start);
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (got < needed)
      throw InputError(fmt::format("{}:{}: expected at least {} fields, got {}", table.source, line_no, needed, got));
    for (std::size_t c = 0; c < n_columns; ++c) {
      const std::string_view field = trim(fields[index[c]]);
      // from_chars semantics reject a leading '+', which spreadsheets write.
      const std::string_view number = !field.empty() && field.front() == '+' ? field.substr(1) : field;
      double v = 0;
      const auto result = fast_float::from_chars(number.data(), number.data() + number.size(), v);
      if (number.empty() || result.ec == std::errc::invalid_argument || result.ptr != number.data() + number.size())
        throw InputError(fmt::format("{}:{}: column '{}': '{}' is not a number", table.source, line_no,
                                     columns[c], field));
      const bool spelled_non_finite = number.find_first_of("nNiI") != std::string_view::npos;
      if (result.ec == std::errc::result_out_of_range || (!std::isfinite(v) && !spelled_non_finite))
        throw InputError(fmt::format("{}:{}: column '{}': '{}' is out of range", table.source, line_no, columns[c],
                                     field));
      if (!std::isfinite(v))
        throw calib::CalibrationRefused(fmt::format("{}:{}: column '{}': non-finite value '{}'", table.source,
                                                    line_no, columns[c], field));
      row[c] = v;
    }
    values.insert(values.end(), row.begin(), row.end());
    table.lines.push_back(line_no);
  }
  const auto n = static_cast<Eigen::Index>(table.lines.size());
  table.raw = Eigen::Map<const calib::Samples>(values.data(), static_cast<Eigen::Index>(n_columns), n);
  return table;
}

}  // namespace hh::cli

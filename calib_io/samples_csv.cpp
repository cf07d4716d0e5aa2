// SPDX-License-Identifier: MIT
#include "calib_io/samples_csv.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <exception>
#include <future>
#include <string_view>

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include "calib_io/csv_error.hpp"
#include "calib_io/csv_text.hpp"
#include "calib_io/input_bytes.hpp"
#include "common/echo.hpp"

namespace hh::calib_io {
namespace {

// Numbers a row may need: x, y, z, |B|, three reference components, temperature, the disturbance currents.
constexpr std::size_t kMaxValues = 8 + kMaxDisturbanceColumns;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

// The header's names for a message: each escaped, at most 20 of them.
std::string shown_names(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < 20; ++i) out += (i ? ", " : "") + echo(names[i], 40);
  if (names.size() > 20) out += fmt::format(", ... ({} in all)", names.size());
  return out;
}

std::string header_name(std::string_view field) { return lower(unquoted(field)); }

struct RowFormat {
  const std::string& source;
  const std::vector<std::string>& columns;  // the names asked for, in output order
  std::vector<int> wanted;                  // per field up to the last needed one: the output slot it fills, or -1
};

struct Rows {
  std::size_t count = 0;     // rows written
  std::exception_ptr error;  // the first malformed line of this chunk
};

// One forward pass over the bytes [p, end) whose first line follows line `line_no`, writing K values per data
// row to `out` (room for one row per line break): numbers are parsed in place, and a line is split only as
// far as its last needed field.
Rows parse_rows(const RowFormat& format, const char* p, const char* const end, std::size_t line_no, double* out) try {
  const auto& columns = format.columns;
  const auto& wanted = format.wanted;
  const std::size_t needed = wanted.size();
  const std::size_t k = columns.size();
  Rows rows;
  auto is_blank = [](char c) { return c == ' ' || c == '\t'; };
  auto field_text = [&](const char* from) {  // for messages only
    const char* to = from;
    while (to < end && *to != ',' && *to != '\n' && *to != '\r') ++to;
    return std::string(trim(std::string_view(from, static_cast<std::size_t>(to - from))));
  };
  auto shown = [&](const char* from) {  // bounded and escaped: a field may be megabytes or hold escapes
    return echo(field_text(from));
  };
  auto short_row = [&](std::size_t got) {
    return CsvError({format.source, line_no, {}}, fmt::format("expected at least {} fields, got {}", needed, got));
  };
  double row[kMaxValues] = {};
  while (p < end) {
    ++line_no;
    const char* q = p;
    while (q < end && is_blank(*q)) ++q;
    if (q == end || *q == '\n' || *q == '\r' || *q == '#') {  // blank or comment line
      const void* nl = std::memchr(q, '\n', static_cast<std::size_t>(end - q));
      p = nl ? static_cast<const char*>(nl) + 1 : end;
      continue;
    }
    for (std::size_t f = 0; f < needed; ++f) {
      const char* field_start = q;
      if (wanted[f] >= 0) {
        while (q < end && is_blank(*q)) ++q;
        const char* number = q < end && *q == '+' ? q + 1 : q;  // from_chars semantics reject '+'
        double v = 0;
        const auto result = fast_float::from_chars(number, end, v);
        q = result.ptr;
        while (q < end && (is_blank(*q) || *q == '\r')) ++q;
        const bool at_separator = q == end || *q == ',' || *q == '\n';
        const CsvLocation where{format.source, line_no, columns[static_cast<std::size_t>(wanted[f])]};
        if (result.ec == std::errc::invalid_argument || !at_separator) {
          if (field_text(field_start).empty() && (q == end || *q != ',')) throw short_row(f);
          throw CsvError(where, fmt::format("{} is not a number", shown(field_start)));
        }
        const std::string_view parsed(number, static_cast<std::size_t>(result.ptr - number));
        if (result.ec == std::errc::result_out_of_range ||
            (!std::isfinite(v) && parsed.find_first_of("nNiI") == std::string_view::npos))
          throw CsvError(where, fmt::format("{} is out of range", shown(field_start)));
        if (!std::isfinite(v)) throw NonFiniteValue(where, fmt::format("non-finite value {}", shown(field_start)));
        row[wanted[f]] = v;
      } else {
        while (q < end && *q != ',' && *q != '\n') ++q;
      }
      if (f + 1 < needed) {
        if (q == end || *q != ',') throw short_row(f + 1);
        ++q;
      }
    }
    std::copy(row, row + k, out + k * rows.count++);
    const void* nl = std::memchr(q, '\n', static_cast<std::size_t>(end - q));
    p = nl ? static_cast<const char*>(nl) + 1 : end;
  }
  return rows;
} catch (...) {
  Rows failed;
  failed.error = std::current_exception();
  return failed;
}

// The raw columns asked for, or found: x,y,z, else x_uT,y_uT,z_uT.
std::vector<std::string> raw_names(const ColumnSpec& spec, const std::vector<std::string>& header) {
  if (!spec.raw.empty()) return spec.raw;
  const auto has = [&](const char* n) { return std::find(header.begin(), header.end(), n) != header.end(); };
  if (!has("x") && has("x_ut")) return {"x_uT", "y_uT", "z_uT"};
  return {"x", "y", "z"};
}

// From this size the rows are parsed on two threads: 1 MB is about 3e4 rows of x,y,z, where a thread (tens of
// µs) costs far less than half the parse (1e5 rows: about 8 ms).
constexpr std::ptrdiff_t kParallelParseBytes = 1 << 20;

// All values of the file, K per row, in the order of `columns`; the matrix K x N.
template <typename Matrix>
Matrix parse_values(std::string_view text, std::size_t pos, std::size_t line_no, const RowFormat& format) {
  const std::size_t k = format.columns.size();
  // Large inputs are parsed in two halves on two threads, split at a line break; the first half's line count
  // gives the second its line numbers. An error in the first half is the one reported (the first in the file).
  // Rows go straight into the matrix, sized by the line breaks (an upper bound on the rows).
  const char* data_begin = text.data() + pos;
  const char* data_end = text.data() + text.size();
  // Lines in [a, b): its line breaks, plus an unterminated last line. Exact, so that a file without comment
  // or blank lines fills the matrix with no copy.
  const auto lines_in = [](const char* a, const char* b) {
    return static_cast<std::size_t>(std::count(a, b, '\n')) + (b > a && b[-1] != '\n' ? 1 : 0);
  };
  const char* mid = data_end;
  if (data_end - data_begin > kParallelParseBytes) {
    const char* half = data_begin + (data_end - data_begin) / 2;
    const void* nl = std::memchr(half, '\n', static_cast<std::size_t>(data_end - half));
    mid = nl ? static_cast<const char*>(nl) + 1 : data_end;
  }
  const std::size_t first_capacity = lines_in(data_begin, mid);
  const std::size_t second_capacity = lines_in(mid, data_end);
  Matrix values(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(first_capacity + second_capacity));
  double* out = values.data();
  Rows first, second;
  if (mid < data_end) {
    auto later = std::async(std::launch::async, [&] {
      return parse_rows(format, mid, data_end, line_no + first_capacity, out + k * first_capacity);
    });
    first = parse_rows(format, data_begin, mid, line_no, out);
    second = later.get();
  } else {
    first = parse_rows(format, data_begin, data_end, line_no, out);
  }
  if (first.error) std::rethrow_exception(first.error);
  if (second.error) std::rethrow_exception(second.error);
  // Close the gap comment and blank lines left in the first half, then trim.
  if (second.count && first.count < first_capacity)
    std::memmove(out + k * first.count, out + k * first_capacity, k * second.count * sizeof(double));
  if (first.count + second.count < first_capacity + second_capacity)
    values.conservativeResize(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(first.count + second.count));
  return values;
}

}  // namespace

std::vector<std::string> split_column_list(const std::string& list, std::size_t count, const std::string& option) {
  std::vector<std::string> names;
  for (std::size_t start = 0;;) {
    const std::size_t comma = list.find(',', start);
    names.emplace_back(
        trim(std::string_view(list).substr(start, comma == std::string::npos ? comma : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (names.size() != count || std::any_of(names.begin(), names.end(), [](const auto& n) { return n.empty(); }))
    throw InputError(fmt::format("{} '{}': expected {} column names separated by commas", option, list, count));
  return names;
}

std::vector<std::string> split_column_names(const std::string& list, std::size_t max_count,
                                            const std::string& option) {
  const auto count = static_cast<std::size_t>(std::count(list.begin(), list.end(), ',')) + 1;
  if (count > max_count)
    throw InputError(
        fmt::format("{} '{}': {} column names, at most {} are read", option, echo(list, 80), count, max_count));
  std::vector<std::string> names = split_column_list(list, count, option);
  for (std::size_t k = 0; k < names.size(); ++k)
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(k), names[k]) !=
        names.begin() + static_cast<std::ptrdiff_t>(k))
      throw InputError(fmt::format("{} '{}': column '{}' is named twice", option, echo(list, 80), names[k]));
  return names;
}

SampleTable read_samples_csv(const std::string& path, const ColumnSpec& spec) {
  if (!spec.reference.empty() && spec.reference.size() != 3)
    throw InputError("the reference columns must be three names (BX,BY,BZ)");
  if (!spec.raw.empty() && spec.raw.size() != 3) throw InputError("the raw columns must be three names (X,Y,Z)");
  if (spec.disturbance.size() > kMaxDisturbanceColumns)
    throw InputError(fmt::format("at most {} disturbance columns are read", kMaxDisturbanceColumns));
  SampleTable table;
  table.source = path == "-" ? "stdin" : path;
  const InputBytes input(path);
  std::string_view text = input.text();
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte-order mark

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
  const std::vector<std::string> default_raw = spec.raw.empty() ? std::vector<std::string>{"x", "y", "z"} : spec.raw;
  if (!have_header)
    throw CsvError({table.source, 0, {}}, fmt::format("no header row (expected a line naming the columns {})",
                                                      fmt::join(default_raw, ", ")));
  std::vector<std::string> names;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    names.push_back(header_name(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }

  table.raw_columns = raw_names(spec, names);
  std::vector<std::string> columns = table.raw_columns;
  if (spec.magnitude) columns.push_back(*spec.magnitude);
  columns.insert(columns.end(), spec.reference.begin(), spec.reference.end());
  if (spec.temperature) columns.push_back(*spec.temperature);
  columns.insert(columns.end(), spec.disturbance.begin(), spec.disturbance.end());

  std::vector<std::size_t> index;
  for (const auto& wanted : columns) {
    const std::string key = lower(wanted);
    const auto count = std::count(names.begin(), names.end(), key);
    if (count == 0)
      throw CsvError({table.source, line_no, wanted},
                     fmt::format("{}:{}: missing column '{}' (header has: {})", table.source, line_no, wanted,
                                 shown_names(names)),
                     CsvError::Verbatim{});
    if (count > 1) throw CsvError({table.source, line_no, wanted}, "appears twice");
    if (std::count(columns.begin(), columns.end(), wanted) > 1)
      throw InputError(fmt::format("column '{}' is asked for twice", wanted));
    index.push_back(static_cast<std::size_t>(std::find(names.begin(), names.end(), key) - names.begin()));
  }
  const std::size_t needed = *std::max_element(index.begin(), index.end()) + 1;
  std::vector<int> wanted(needed, -1);
  for (std::size_t c = 0; c < index.size(); ++c) wanted[index[c]] = static_cast<int>(c);
  const RowFormat format{table.source, columns, wanted};

  RowSelection selection = select_rows(text.substr(pos), line_no, names, spec.rows, table.source);
  table.sensor = selection.sensor;
  table.other_sensor_rows = selection.other_sensor_rows;
  table.flagged_rows = selection.flagged_rows;
  if (!selection.text.empty()) {  // the left-out lines blanked: the parser skips them, line numbers hold
    text = selection.text;
    pos = 0;
  }

  if (columns.size() == 3) {  // straight into the samples, no copy
    table.raw = parse_values<calib::Samples>(text, pos, line_no, format);
    return table;
  }
  const Eigen::MatrixXd values = parse_values<Eigen::MatrixXd>(text, pos, line_no, format);
  if (values.cols() == 0) {  // a header and no rows: every block of values' null buffer would be undefined
    table.raw.resize(3, 0);
    if (spec.magnitude) table.magnitude_uT.resize(0);
    if (!spec.reference.empty()) table.reference_uT.resize(3, 0);
    if (spec.temperature) table.temperature_C.resize(0);
    table.current_A.resize(static_cast<Eigen::Index>(spec.disturbance.size()), 0);
    return table;
  }
  table.raw = values.topRows<3>();
  Eigen::Index row = 3;
  if (spec.magnitude) table.magnitude_uT = values.row(row++).transpose();
  if (!spec.reference.empty()) {
    table.reference_uT = values.middleRows<3>(row);
    row += 3;
  }
  if (spec.temperature) table.temperature_C = values.row(row++).transpose();
  table.current_A = values.bottomRows(static_cast<Eigen::Index>(spec.disturbance.size()));
  table.disturbance_columns = spec.disturbance;
  return table;
}

}  // namespace hh::calib_io

#include "harness/samples_csv.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <future>
#include <stdexcept>
#include <string_view>

#include <fast_float/fast_float.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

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
  // A regular file is read in one piece; a pipe in chunks.
  if (f != stdin && std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    std::rewind(f);
    if (size > 0) {
      data.resize(static_cast<std::size_t>(size));
      data.resize(std::fread(data.data(), 1, data.size(), f));
    }
  }
  char buffer[1 << 16];
  std::size_t got;
  while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0) data.append(buffer, got);
  const bool failed = std::ferror(f) != 0;
  if (f != stdin) std::fclose(f);
  if (failed) throw InputError(fmt::format("{}: read error", path));
  return data;
}

namespace {

struct RowFormat {
  const std::string& source;
  const std::vector<std::string>& columns;
  std::vector<int> wanted;  // per field up to the last needed one: the output column it fills, or -1
};

struct Rows {
  std::size_t count = 0;     // rows written
  std::exception_ptr error;  // the first malformed line of this chunk
};

// One forward pass over the bytes [p, end) whose first line follows line `line_no`, writing 3 values per data
// row to `out` (room for one row per line break): numbers are parsed in place, and a line is split only as
// far as its last needed field.
Rows parse_rows(const RowFormat& format, const char* p, const char* const end, std::size_t line_no, double* out) try {
  const auto& table = format;
  const auto& columns = format.columns;
  const auto& wanted = format.wanted;
  const std::size_t needed = wanted.size();
  Rows rows;
  auto is_blank = [](char c) { return c == ' ' || c == '\t'; };
  auto field_text = [&](const char* from) {  // for messages only
    const char* to = from;
    while (to < end && *to != ',' && *to != '\n' && *to != '\r') ++to;
    return std::string(trim(std::string_view(from, static_cast<std::size_t>(to - from))));
  };
  double row[3] = {0, 0, 0};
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
        const std::string_view column = columns[static_cast<std::size_t>(wanted[f])];
        if (result.ec == std::errc::invalid_argument || !at_separator) {
          if (field_text(field_start).empty() && (q == end || *q != ','))
            throw InputError(
                fmt::format("{}:{}: expected at least {} fields, got {}", table.source, line_no, needed, f));
          throw InputError(fmt::format("{}:{}: column '{}': '{}' is not a number", table.source, line_no, column,
                                       field_text(field_start)));
        }
        const std::string_view parsed(number, static_cast<std::size_t>(result.ptr - number));
        if (result.ec == std::errc::result_out_of_range ||
            (!std::isfinite(v) && parsed.find_first_of("nNiI") == std::string_view::npos))
          throw InputError(fmt::format("{}:{}: column '{}': '{}' is out of range", table.source, line_no, column,
                                       field_text(field_start)));
        if (!std::isfinite(v))
          throw calib::CalibrationRefused(fmt::format("{}:{}: column '{}': non-finite value '{}'", table.source,
                                                      line_no, column, field_text(field_start)));
        row[wanted[f]] = v;
      } else {
        while (q < end && *q != ',' && *q != '\n') ++q;
      }
      if (f + 1 < needed) {
        if (q == end || *q != ',')
          throw InputError(
              fmt::format("{}:{}: expected at least {} fields, got {}", table.source, line_no, needed, f + 1));
        ++q;
      }
    }
    std::copy(row, row + 3, out + 3 * rows.count++);
    const void* nl = std::memchr(q, '\n', static_cast<std::size_t>(end - q));
    p = nl ? static_cast<const char*>(nl) + 1 : end;
  }
  return rows;
} catch (...) {
  Rows failed;
  failed.error = std::current_exception();
  return failed;
}

}  // namespace

// The bytes of the input: a regular file is mapped (no copy, and no fresh pages to fault in, which is most of
// the cost of a copy on a virtual machine); standard input and pipes are read.
class InputBytes {
 public:
  explicit InputBytes(const std::string& path) {
    if (path != "-") {
      const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) throw InputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
      struct stat st {};
      if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
        void* m = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (m != MAP_FAILED) {
          map_ = m;
          size_ = static_cast<std::size_t>(st.st_size);
          ::madvise(map_, size_, MADV_SEQUENTIAL);
        }
      }
      ::close(fd);
      if (map_) return;
    }
    copy_ = read_all(path);
  }
  ~InputBytes() {
    if (map_) ::munmap(map_, size_);
  }
  InputBytes(const InputBytes&) = delete;
  InputBytes& operator=(const InputBytes&) = delete;
  [[nodiscard]] std::string_view text() const {
    return map_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(copy_);
  }

 private:
  void* map_ = nullptr;
  std::size_t size_ = 0;
  std::string copy_;
};

SampleTable read_samples_csv(const std::string& path, const std::vector<std::string>& columns) {
  if (columns.size() != 3) throw std::invalid_argument("read_samples_csv reads exactly three columns");
  SampleTable table;
  table.source = path == "-" ? "stdin" : path;
  const InputBytes input(path);
  const std::string_view text = input.text();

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
  // wanted[f]: which output column field f fills, or -1.
  std::vector<int> wanted(needed, -1);
  for (std::size_t c = 0; c < index.size(); ++c) wanted[index[c]] = static_cast<int>(c);
  const RowFormat format{table.source, columns, wanted};

  // Large inputs are parsed in two halves on two threads, split at a line break; the first half's line count
  // gives the second its line numbers. An error in the first half is the one reported (the first in the file).
  // Rows go straight into the sample matrix, sized by the line breaks (an upper bound on the rows).
  const char* data_begin = text.data() + pos;
  const char* data_end = text.data() + text.size();
  // Lines in [a, b): its line breaks, plus an unterminated last line. Exact, so that a file without comment
  // or blank lines fills the matrix with no copy.
  const auto lines_in = [](const char* a, const char* b) {
    return static_cast<std::size_t>(std::count(a, b, '\n')) + (b > a && b[-1] != '\n' ? 1 : 0);
  };
  const char* mid = data_end;
  if (data_end - data_begin > (1 << 22)) {
    const void* nl = std::memchr(data_begin + (data_end - data_begin) / 2, '\n',
                                 static_cast<std::size_t>(data_end - (data_begin + (data_end - data_begin) / 2)));
    mid = nl ? static_cast<const char*>(nl) + 1 : data_end;
  }
  const std::size_t first_capacity = lines_in(data_begin, mid);
  const std::size_t second_capacity = lines_in(mid, data_end);
  table.raw.resize(3, static_cast<Eigen::Index>(first_capacity + second_capacity));
  double* out = table.raw.data();
  Rows first, second;
  if (mid < data_end) {
    auto later = std::async(std::launch::async, [&] {
      return parse_rows(format, mid, data_end, line_no + first_capacity, out + 3 * first_capacity);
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
    std::memmove(out + 3 * first.count, out + 3 * first_capacity, 3 * second.count * sizeof(double));
  if (first.count + second.count < first_capacity + second_capacity)
    table.raw.conservativeResize(3, static_cast<Eigen::Index>(first.count + second.count));
  return table;
}

}  // namespace hh::cli

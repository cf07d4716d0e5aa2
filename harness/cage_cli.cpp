// SPDX-License-Identifier: MIT
#include "harness/cage_cli.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include <fmt/format.h>
#include <unistd.h>

#include "common/diagnostic_output.hpp"
#include "common/echo.hpp"
#include "common/errors.hpp"
#include "runner/model_ambient.hpp"

namespace hh::cli {

cage::EventSink stderr_event_sink() {
  // Best-effort: a closed stderr (`2>&1 | head`) or a reader that stopped reading must neither throw out of the
  // cage's safe stop nor hold it.
  return [](const cage::CageEvent& e) {
    if (e.thrown) return;  // the error that follows says it; once is enough
    diag::print(stderr, "harness: [{}] {}: {}\n", cage::to_string(e.kind), e.source, e.message);
  };
}

void check_cage_output_file(const std::string& file) {
  namespace fs = std::filesystem;
  const fs::path path(file);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::exists(status)) {
    if (fs::is_directory(status)) throw InputError(fmt::format("--out {}: is a directory", echo(file)));
    if (!fs::is_regular_file(status))
      throw InputError(
          fmt::format("--out {}: not a regular file (a device or a pipe): refusing to write it", echo(file)));
    try {
      (void)cage::load_cage_config(file);
    } catch (const InputError& e) {
      throw InputError(fmt::format(
          "--out {}: exists and is not a cage configuration ({}): refusing to overwrite it; give a new file or "
          "the cage file itself",
          echo(file), e.what()));
    }
  }
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw InputError(fmt::format("--out {}: no directory {}", echo(file), echo(dir.string())));
  std::string probe = (dir / ".harness-write-check-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0)
    throw InputError(
        fmt::format("--out {}: cannot write in {}: {}", echo(file), echo(dir.string()), std::strerror(errno)));
  ::close(fd);
  ::unlink(probe.c_str());
}

cage::CageConfig load_cage_with_ambient(const std::string& file) { return runner::load_cage_with_ambient(file); }

Eigen::Vector3d parse_vector3(std::string_view text, std::string_view option) {
  std::vector<double> values;
  std::string_view rest = text;
  while (true) {
    const auto comma = rest.find(',');
    std::string_view item = rest.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    double v = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() || !std::isfinite(v))
      throw InputError(fmt::format("{} {}: {} is not a number (expected X,Y,Z)", option, echo(text), echo(item)));
    values.push_back(v);
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  if (values.size() != 3)
    throw InputError(fmt::format("{} {}: expected 3 numbers X,Y,Z, got {}", option, echo(text), values.size()));
  return {values[0], values[1], values[2]};
}

std::string describe_readback(const cage::SupplyReadback& r) {
  return fmt::format("{:<3} set {:6.2f} V {:7.4f} A, out {:6.2f} V {:7.4f} A, {}{}, protection {}",
                     r.output_on ? "on" : "off", r.voltage_set_V, r.current_set_A, r.voltage_out_V, r.current_out_A,
                     to_string(r.regulation), r.regulation_inferred ? " (inferred)" : "", to_string(r.protection));
}

}  // namespace hh::cli

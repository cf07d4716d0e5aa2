// SPDX-License-Identifier: MIT
// libFuzzer target: a scalar reference's spec and an instrument's bytes (issue 24). The input's first line is
// the spec's query (column, quality_column, pattern=RE2, unit, max_line_bytes, ...); the rest is what the
// instrument sends, cut into lines by the serial reader's LineSplitter, in chunks whose sizes the spec line's
// length picks, and each line read by the line grammar. fuzz/run.sh gives this target a 2 s limit per input:
// parsing is linear in the input, whatever the pattern, so any input near that is a finding.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>

#include "common/errors.hpp"
#include "fuzz_input.hpp"
#include "sensors/line_splitter.hpp"
#include "sensors/scalar_line_format.hpp"
#include "sensors/scalar_reference.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input = hh::fuzz::text_of(data, size);
  const auto nl = input.find('\n');
  if (nl == std::string_view::npos) return 0;
  std::optional<hh::sensors::ScalarLineParser> parser;
  std::size_t max_line_bytes = 512;
  try {
    const auto spec =
        hh::sensors::parse_scalar_reference_spec("serial:/dev/null?" + std::string(input.substr(0, nl)));
    parser.emplace(spec.format);
    max_line_bytes = static_cast<std::size_t>(spec.serial.max_line_bytes);
  } catch (const hh::InputError&) {
    hh::sensors::ScalarLineFormat plain;
    plain.column = static_cast<int>(1 + nl % 7);
    plain.quality_column = 1 + static_cast<int>(nl % 3);
    parser.emplace(plain);
  }
  hh::sensors::LineSplitter splitter(max_line_bytes);
  std::deque<hh::sensors::TimedLine> lines;
  std::string_view bytes = input.substr(nl + 1);
  const std::size_t chunk = 1 + nl % 97;
  const auto now = std::chrono::steady_clock::now();
  while (!bytes.empty()) {
    if (!splitter.take(bytes.substr(0, chunk), now, lines)) break;  // refused: too long a line
    if (bytes.size() > chunk && bytes[chunk] == '\x01') splitter.drop_to_line_end();
    bytes.remove_prefix(std::min(chunk, bytes.size()));
  }
  for (const auto& line : lines) {
    if (line.text.empty() || line.text.size() > max_line_bytes) __builtin_trap();
    if (line.text.find('\n') != std::string::npos) __builtin_trap();
    const char last = line.text.back();
    if (last == '\r' || last == ' ' || last == '\t') __builtin_trap();
    const hh::sensors::ScalarLine parsed = parser->parse(line.text);
    if (parsed.value_uT && !std::isfinite(*parsed.value_uT)) __builtin_trap();
    if (parsed.quality && !std::isfinite(*parsed.quality)) __builtin_trap();
  }
  return 0;
}

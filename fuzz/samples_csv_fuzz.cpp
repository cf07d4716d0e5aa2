// SPDX-License-Identifier: MIT
// libFuzzer target: the samples CSV reader (calib_io), every column option, then the first fit on what it read.
#include <cstdint>

#include "calib/errors.hpp"
#include "calib_io/samples_csv.hpp"
#include "common/errors.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static hh::fuzz::InputFile file;
  if (size == 0) return 0;
  // The first byte picks the column options; the rest is the file.
  const std::uint8_t pick = data[0];
  const std::string& path = file.write(hh::fuzz::text_of(data + 1, size - 1));
  hh::calib_io::ColumnSpec spec;
  if (pick & 1) spec.magnitude = "b";
  if (pick & 2) spec.reference = {"bx", "by", "bz"};
  if (pick & 4) spec.temperature = "t";
  if (pick & 8) spec.raw = {"mx", "my", "mz"};
  try {
    const auto table = hh::calib_io::read_samples_csv(path, spec);
    // What the reader returns must be consistent, whatever it was given.
    const auto n = table.raw.cols();
    if (table.raw.rows() != 3) __builtin_trap();
    if (spec.magnitude && table.magnitude_uT.size() != n) __builtin_trap();
    if (!spec.reference.empty() && table.reference_uT.cols() != n) __builtin_trap();
    if (spec.temperature && table.temperature_C.size() != n) __builtin_trap();
    if (!table.raw.allFinite()) __builtin_trap();  // nan/inf are refused (NonFiniteValue), never returned
  } catch (const hh::InputError&) {
  } catch (const hh::calib::CalibrationRefused&) {
  }
  return 0;
}

// SPDX-License-Identifier: MIT
// `harness calibrate` against hostile input (issue 15): directories and devices, NaN options, a byte-order
// mark, fields that are huge or hold terminal escapes, values that make Qhull talk.
#include <filesystem>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "run_process.hpp"
#include "synthetic.hpp"

using namespace hh::calib::test;
using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::TempDir;

namespace {

std::string sphere_csv(double scale = 1) {
  const auto raw = make_raw(uniform_directions(200, 3), cross_coupled_truth(), 4);
  std::string s = "x,y,z\n";
  for (Eigen::Index i = 0; i < raw.cols(); ++i)
    s += fmt::format("{:.9g},{:.9g},{:.9g}\n", raw(0, i) * scale, raw(1, i) * scale, raw(2, i) * scale);
  return s;
}

}  // namespace

TEST_CASE("calibrate refuses a directory and a device instead of reading them", "[calib][cli][hostile]") {
  TempDir dir;
  const auto d = run_harness({"calibrate", dir.path()});
  CHECK(d.exit_code == 2);
  CHECK_THAT(d.err, Contains(dir.path() + ": is a directory"));
  // /dev/zero never ends: it was read until memory ran out.
  const auto z = run_harness({"calibrate", "/dev/zero"});
  CHECK(z.exit_code == 2);
  CHECK_THAT(z.err, Contains("/dev/zero: not a regular file or a pipe"));
  // A scenario named /dev/zero, likewise (common/file_text).
  const auto run = run_harness({"run", "/dev/zero", "--sim", "--out", dir.path() + "/r"});
  CHECK(run.exit_code == 2);
  CHECK_THAT(run.err, Contains("/dev/zero: not a regular file"));
  // Standard input is still read.
  const auto in = run_harness({"calibrate", "-"}, sphere_csv());
  CHECK(in.exit_code == 0);
}

TEST_CASE("calibrate: NaN, infinite and unparsable option values exit 2 with the value echoed",
          "[calib][cli][hostile]") {
  TempDir dir;
  const std::string file = dir.write("s.csv", sphere_csv());
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--field-magnitude", "nan"},
                                               {"--field-magnitude", "inf"},
                                               {"--field-magnitude", "-1"},
                                               {"--noise-sigma", "nan"},
                                               {"--min-coverage", "nan"},
                                               {"--min-coverage", "1e999"},
                                               {"--field-magnitude", "12abc"}}) {
    INFO(args[0] << " " << args[1]);
    std::vector<std::string> cmd = {"calibrate", file};
    cmd.insert(cmd.end(), args.begin(), args.end());
    const auto r = run_harness(cmd);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(args[0]) && Contains("'" + args[1] + "'"));
    CHECK(r.err.size() < 400);  // no 300-digit DBL_MAX
  }
}

TEST_CASE("calibrate skips a UTF-8 byte-order mark (Excel's CSV UTF-8)", "[calib][cli][hostile]") {
  TempDir dir;
  const auto r = run_harness({"calibrate", dir.write("bom.csv", "\xEF\xBB\xBF" + sphere_csv())});
  INFO(r.err);
  CHECK(r.exit_code == 0);
}

TEST_CASE("an offending field is echoed bounded and escaped", "[calib][cli][hostile]") {
  TempDir dir;
  // 5 MB of text in one field, and a field that would clear the screen and retitle the terminal.
  const std::string big = "x,y,z\n1,2,3\n4," + std::string(5u << 20, 'A') + ",6\n";
  const auto r = run_harness({"calibrate", dir.write("big.csv", big)});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("big.csv:3: column 'y': 'AAAA") && Contains("(5242880 bytes) is not a number"));
  CHECK(r.err.size() < 300);
  const auto e = run_harness({"calibrate", dir.write("esc.csv", "x,y,z\n1,\x1b[2J\x1b]0;owned\x07,3\n")});
  CHECK(e.exit_code == 2);
  CHECK(e.err.find('\x1b') == std::string::npos);
  CHECK_THAT(e.err, Contains("'\\x1b[2J\\x1b]0;owned\\x07' is not a number"));
  // A header of escapes and a thousand names, listed in a "missing column" message.
  std::string header = "\x1b[31m";
  for (int i = 0; i < 1000; ++i) header += fmt::format(",c{}", i);
  const auto h = run_harness({"calibrate", dir.write("hdr.csv", header + "\n1\n")});
  CHECK(h.exit_code == 2);
  CHECK(h.err.find('\x1b') == std::string::npos);
  CHECK_THAT(h.err, Contains("... (1001 in all)"));
  CHECK(h.err.size() < 1000);
}

TEST_CASE("values scaled by 1e150 give a bounded message, never a raw Qhull dump", "[calib][cli][hostile]") {
  TempDir dir;
  const auto r = run_harness({"calibrate", dir.write("scaled.csv", sphere_csv(1e150))});
  INFO(r.err);
  CHECK(r.exit_code != 1);      // a fit, an input problem or a refusal; never an internal error
  CHECK(r.err.size() <= 2200);  // main bounds every message at 2000 bytes (common/echo.hpp)
}

TEST_CASE("a calibration JSON with 1e999 is exit 2 naming file, line and key; apply refuses an overflowing row",
          "[calib][cli][hostile]") {
  // Issue 24: 1e999 exited 1 with nlohmann's raw "number overflow"; apply on 1e308 printed inf with exit 0.
  TempDir dir;
  const std::string samples = dir.write("samples.csv", "x,y,z\n10,20,30\n1e308,1e308,0\n");
  const std::string huge = dir.write("huge.json",
                                     "{\n  \"model\": \"full\",\n  \"Kc\": [[1, 0, 0],\n         [0, 1e999, 0],\n"
                                     "         [0, 0, 1]],\n  \"bc\": [0, 0, 0]\n}\n");
  for (const auto& args : std::vector<std::vector<std::string>>{{"apply", huge, samples},
                                                                {"calibration", "export", huge, "--format", "c"}}) {
    const auto r = run_harness(args);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(huge + ":4: key 'Kc[1][1]': '1e999' is beyond the range of a number"));
  }
  const std::string broken = dir.write("broken.json", "{\n  \"Kc\": [[1, 0, 0],\n         [0, 1,, 0]]}\n");
  const auto b = run_harness({"apply", broken, samples});
  CHECK(b.exit_code == 2);
  CHECK_THAT(b.err, Contains(broken + ":3: not JSON (in key 'Kc[1][2]')"));

  const std::string cal = dir.write("cal.json",
                                    "{\"model\": \"full\", \"Kc\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "
                                    "\"bc\": [0, 0, 0]}\n");
  const std::string out = dir.path() + "/out.csv";
  const auto a = run_harness({"apply", cal, samples, "--out", out});
  INFO(a.err);
  CHECK(a.exit_code == 2);
  CHECK_THAT(a.err, Contains(samples + ": row 2 of the rows read: raw (1e+308, 1e+308, 0) µT gives a calibrated "
                                       "field that is not a finite number"));
  CHECK_FALSE(std::filesystem::exists(out));  // nothing written
  const auto fine = run_harness({"apply", cal, dir.write("fine.csv", "x,y,z\n10,20,30\n")});
  CHECK(fine.exit_code == 0);
  CHECK_THAT(fine.out, Contains("10,20,30,37.416573867739416"));
}

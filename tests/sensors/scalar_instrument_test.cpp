// SPDX-License-Identifier: MIT
// The scalar reference against an instrument written independently of it (tests/sensors/scalar_instrument.py,
// a precession magnetometer on a pseudo-terminal that counts |B| over its whole period and sends the mean) at
// 0.2, 1 and 5 Hz, and the line grammar on its own (issue 24): readings whose count window began before the
// dwell are skipped, a line's tail never comes back as a line, quality, unit and range are checked, a pattern is
// matched in linear time, and a stop request ends a wait for a reading at once.
#include "tests/sensors/scalar_instrument.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <string>
#include <thread>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "common/errors.hpp"
#include "common/stop_signal.hpp"
#include "run_process.hpp"
#include "sensors/scalar_line_format.hpp"
#include "sensors/scalar_reference.hpp"
#include "sensors/serial_line_reader.hpp"

using namespace hh;
using namespace hh::sensors;
using Catch::Matchers::Contains;
using hh::test::ScalarInstrument;

namespace {

// Wall time since t0, divided by the tests' time factor (HARNESS_TIME_FACTOR under a sanitizer).
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / hh::test::time_factor();
}

// GEM-style lines: "SEQ FIELD QUALITY", the field in nT in column 2, the quality in column 3.
ScalarReferenceSpec gem_spec(const ScalarInstrument& instrument, double rate_hz, const std::string& extra = "") {
  return parse_scalar_reference_spec(fmt::format("serial:{}?column=2&quality_column=3&min_quality=50&timeout_s={}{}",
                                                 instrument.device(), 2.5 / rate_hz + 2, extra));
}

// The instrument's next stdout line that is `word`, within 20 s.
void wait_for(const ScalarInstrument& instrument, const std::string& word) { instrument.wait_for_line(word, 20); }

}  // namespace

TEST_CASE("a reading whose count window began before the dwell is skipped, at 0.2, 1 and 5 Hz",
          "[sensors][scalar][serial][instrument]") {
  // Before issue 24 the first reading after the dwell's start was used: its window had counted the field
  // before the change too (one point 217 nT off against σ 0.1 nT).
  for (const double rate_hz : {5.0, 1.0, 0.2}) {
    INFO(fmt::format("{} Hz", rate_hz));
    ScalarInstrument instrument({"--rate", fmt::format("{}", rate_hz)});
    SerialScalarReference reference(gem_spec(instrument, rate_hz));
    CHECK(reference.read_magnitude_uT() == Approx(48.0).margin(1e-6));  // the rate is known from here on
    const int readings = rate_hz < 1 ? 1 : 3;
    for (const double field_nT : {50000.0, 40000.0}) {
      // The field changes in the middle of the instrument's window; the dwell begins just after.
      instrument.command(fmt::format("STEP {}", field_nT));
      wait_for(instrument, "STEPPED");
      reference.discard_pending();
      reference.expect_magnitude_uT(field_nT * 1e-3);
      for (int k = 0; k < readings; ++k) CHECK(reference.read_magnitude_uT() == Approx(field_nT * 1e-3).margin(1e-6));
    }
  }
}

TEST_CASE("window_s states the instrument's count window instead of its period",
          "[sensors][scalar][serial][instrument]") {
  ScalarInstrument instrument({"--rate", "1"});
  // A 0.2 s window: the line that ends 0.5 s after the dwell began counts, as the spec claims.
  SerialScalarReference reference(gem_spec(instrument, 1, "&window_s=0.2"));
  (void)reference.read_magnitude_uT();
  instrument.command("STEP 50000");
  wait_for(instrument, "STEPPED");
  reference.discard_pending();
  const auto t0 = std::chrono::steady_clock::now();
  // This instrument counts over its whole period, so the reading is the mean of both fields: window_s must be
  // the instrument's true window, which is why the default is its period.
  CHECK(reference.read_magnitude_uT() == Approx(49.0).margin(0.05));
  CHECK(seconds_since(t0) < 0.9);
}

TEST_CASE("the tail of a line half read when the dwell begins never comes back as a line",
          "[sensors][scalar][serial][instrument]") {
  // Issue 24: at 5 Hz with column=2, the flush at a set point's start cut a line "000012 480|00.000 99" in two;
  // the tail's second field, the quality 99, was averaged as 99 nT.
  ScalarInstrument instrument({"--rate", "5"});
  instrument.command("SPLIT 40");
  SECTION("the line reader drops to the next line end") {
    SerialLineReader reader({instrument.device(), 9600, 3.0});
    (void)reader.read_line();
    for (int k = 0; k < 5; ++k) {
      wait_for(instrument, "HALF");  // the head of a line is in the driver; its tail follows 40 ms later
      reader.discard_pending();
      const std::string line = reader.read_line();
      INFO(line);
      ScalarLineFormat format;
      format.column = 2;
      format.quality_column = 3;
      const ScalarLine parsed = ScalarLineParser(format).parse(line);
      REQUIRE(parsed.value_uT);
      CHECK(*parsed.value_uT == Approx(48.0).margin(1e-6));
      CHECK(parsed.quality == 99);
    }
  }
  SECTION("the scalar reference reads whole lines only") {
    SerialScalarReference reference(gem_spec(instrument, 5));
    for (int k = 0; k < 5; ++k) {
      wait_for(instrument, "HALF");
      reference.discard_pending();
      CHECK(reference.read_magnitude_uT() == Approx(48.0).margin(1e-6));
    }
  }
}

TEST_CASE("readings without lock, in another unit or out of range are never used",
          "[sensors][scalar][serial][instrument]") {
  ScalarInstrument instrument({"--rate", "5"});
  SerialScalarReference reference(gem_spec(instrument, 5));
  CHECK(reference.read_magnitude_uT() == Approx(48.0).margin(1e-6));
  SECTION("quality below min_quality: skipped, and refused when it lasts") {
    instrument.command("Q 0");
    instrument.command("F 99999");  // what an instrument without lock may print
    reference.discard_pending();
    CHECK_THROWS_WITH(reference.read_magnitude_uT(),
                      Contains("6 lines without a reading in column 2 with quality (column 3) at least "
                               "min_quality=50") &&
                          Contains(" 00'"));
    instrument.command("F 48000");
    instrument.command("Q 99");
    reference.discard_pending();
    CHECK(reference.read_magnitude_uT() == Approx(48.0).margin(1e-6));
  }
  SECTION("µT sent where the spec says nT: refused, naming the unit") {
    instrument.command("UNIT uT");
    reference.discard_pending();
    reference.expect_magnitude_uT(48.0);
    CHECK_THROWS_WITH(reference.read_magnitude_uT(),
                      Contains("reading 0.048 µT") && Contains("the instrument sends uT but the spec says unit=nT"));
    reference.expect_magnitude_uT(std::nullopt);  // no prediction: the range alone refuses it
    CHECK_THROWS_WITH(reference.read_magnitude_uT(), Contains("outside range_uT=1,1000"));
  }
  SECTION("99 999 999 nT and 1e300 nT are outside the plausible range") {
    instrument.command("F 99999999");
    reference.discard_pending();
    CHECK_THROWS_WITH(reference.read_magnitude_uT(), Contains("reading 100000 µT") && Contains("range_uT"));
    instrument.command("F 1e300");
    reference.discard_pending();
    CHECK_THROWS_WITH(reference.read_magnitude_uT(), Contains("outside range_uT"));
  }
}

TEST_CASE("a pattern is matched in linear time, a long line is refused, and a stop request ends the wait",
          "[sensors][scalar][serial][instrument]") {
  ScalarInstrument instrument({"--rate", "0.2"});
  SECTION("a backtracking pattern against a line of a's") {
    // std::regex took exponential time in the number of a's: characterize hung with the coils on.
    SerialScalarReference reference(parse_scalar_reference_spec(
        fmt::format("serial:{}?timeout_s=10&pattern=^((a+|[0-9.]+)+)$", instrument.device())));
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 7; ++k) instrument.command("RAW " + std::string(40, 'a') + "!");
    CHECK_THROWS_WITH(reference.read_magnitude_uT(), Contains("6 lines without a reading in pattern"));
    CHECK(seconds_since(t0) < 3);
  }
  SECTION("a line over max_line_bytes") {
    SerialScalarReference reference(
        parse_scalar_reference_spec(fmt::format("serial:{}?column=2&max_line_bytes=64", instrument.device())));
    instrument.command("RAW x");
    instrument.command("RAW " + std::string(100, '7'));
    CHECK_THROWS_WITH(reference.read_magnitude_uT(), Contains("no line end within 64 bytes"));
  }
  SECTION("SIGINT while a reading is awaited") {
    SerialScalarReference reference(gem_spec(instrument, 0.2, "&timeout_s=60"));
    reference.discard_pending();
    stop_signal::reset();
    std::thread later([] {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      stop_signal::request(SIGINT);
    });
    const auto t0 = std::chrono::steady_clock::now();
    CHECK_THROWS_AS(reference.read_magnitude_uT(), StopRequested);
    CHECK(seconds_since(t0) < 1.0);
    later.join();
    stop_signal::reset();
  }
}

TEST_CASE("the line grammar: columns, quality, decimals, RE2 patterns", "[sensors][scalar]") {
  CHECK(parse_decimal("+48123.45") == 48123.45);
  CHECK(parse_decimal("022195.13") == 22195.13);
  CHECK(parse_decimal("4.8e4") == 48000.0);
  CHECK(parse_decimal("-1") == -1.0);
  for (const char* bad : {"", "inf", "nan", "-inf", "0x10", "1,5", "12abc", "1e999", " 1", "+", "."})
    CHECK_FALSE(parse_decimal(bad));

  ScalarLineFormat gem;
  gem.column = 2;
  gem.quality_column = 3;
  const ScalarLineParser parser(gem);
  const ScalarLine line = parser.parse("120001 ,48123.5; 99\r");
  CHECK(*line.value_uT == Approx(48.1235));
  CHECK(line.quality == 99);
  CHECK_FALSE(parser.parse("120001").value_uT);
  CHECK_FALSE(parser.parse("120001 48123.5").quality);
  CHECK_FALSE(parser.parse("TIME FIELD QUALITY").value_uT);

  ScalarLineFormat pattern;
  pattern.pattern = "F=\\s*([0-9.]+)\\s*uT";
  pattern.uT_per_unit = 1;
  CHECK(*ScalarLineParser(pattern).parse("$MAG,F= 22.195130 uT,Q=9").value_uT == Approx(22.19513));
  // The pattern of issue 24, exponential in std::regex, against 100 000 digits: linear here.
  pattern.pattern = "F=\\s*((\\d+\\.?)+)\\s*nT";
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_FALSE(ScalarLineParser(pattern).parse("F= " + std::string(100000, '1') + " uT").value_uT);
  CHECK(seconds_since(t0) < 1);
  // What RE2 does not do (backreferences, lookaround) is refused when the spec is read.
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyS0?pattern=(a)\\1"),
                    Contains("not a regular expression RE2 accepts"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyS0?pattern=(?=a)(b)"),
                    Contains("not a regular expression RE2 accepts"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyS0?quality_column=3&pattern=(a)"),
                    Contains("quality_column goes with column"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyS0?range_uT=10"), Contains("LO,HI"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyS0?range_uT=10,5"), Contains("LO < HI"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyS0?window_s=-1"), Contains("window_s"));
  const auto spec =
      parse_scalar_reference_spec("serial:/dev/ttyS0?quality_column=3&min_quality=50&window_s=0.5&range_uT=10,120");
  CHECK(spec.format.quality_column == 3);
  CHECK(spec.format.min_quality == 50);
  CHECK(spec.plausibility.window_s == 0.5);
  CHECK(spec.plausibility.min_uT == 10);
  CHECK(spec.plausibility.max_uT == 120);
}

// SPDX-License-Identifier: MIT
// The scalar reference: the serial line reader through a pseudo-terminal pair (the test writes an instrument's
// lines on the master side), the line formats, the connection specs and their refusals, and the simulated
// reference's noise.
#include "sensors/scalar_reference.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include <catch2/catch.hpp>
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include "common/errors.hpp"
#include "sensors/serial_line_reader.hpp"

using namespace hh;
using namespace hh::sensors;
using Catch::Matchers::Contains;

namespace {

// An instrument on the master side of a pty; the reader opens the slave by name.
struct Instrument {
  int master = -1;
  int slave = -1;
  std::string device;
  Instrument() {
    char name[256] = {};
    REQUIRE(::openpty(&master, &slave, name, nullptr, nullptr) == 0);
    device = name;
    // The slave stays open here too, so that the line discipline keeps what is written before the reader opens.
  }
  ~Instrument() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
  void send(const std::string& text) const {
    REQUIRE(::write(master, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  }
  void hang_up() {
    ::close(master);
    master = -1;
    ::close(slave);
    slave = -1;
  }
};

std::string spec_for(const Instrument& i, const std::string& query) { return "serial:" + i.device + "?" + query; }

}  // namespace

TEST_CASE("the serial reader returns whole lines from the instrument", "[sensors][scalar][serial]") {
  Instrument instrument;
  SerialLineReader reader({instrument.device, 9600, 2.0});
  // Raw 8N1 at the rate asked for.
  termios tio{};
  REQUIRE(::tcgetattr(instrument.slave, &tio) == 0);
  CHECK(::cfgetispeed(&tio) == B9600);
  CHECK((tio.c_lflag & ICANON) == 0);

  instrument.send("\r\n120000 022195.13 99\r\n120001 0221");
  CHECK(reader.read_line() == "120000 022195.13 99");  // the blank line skipped, CR dropped
  std::thread later([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    instrument.send("95.21 99\n");
  });
  CHECK(reader.read_line() == "120001 022195.21 99");  // a line split across writes
  later.join();

  // Stale readings dropped.
  instrument.send("120002 030000.00 99\n120003 030000.01 99\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  reader.discard_pending();
  instrument.send("120004 022195.30 99\n");
  CHECK(reader.read_line() == "120004 022195.30 99");
}

TEST_CASE("the serial reader's failures name the device", "[sensors][scalar][serial]") {
  Instrument instrument;
  {
    SerialLineReader reader({instrument.device, 9600, 0.2});
    const auto start = std::chrono::steady_clock::now();
    CHECK_THROWS_WITH(reader.read_line(), Contains(instrument.device) && Contains("no complete line within 0.2 s"));
    CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
    // Exclusive: a second reader of the same port is refused while the first holds it.
    CHECK_THROWS_WITH(SerialLineReader({instrument.device, 9600, 0.2}), Contains("in use by another process"));
  }
  {
    SerialLineReader reader({instrument.device, 9600, 0.5, 64});
    instrument.send(std::string(200, 'x'));  // noise at the wrong baud rate looks like this: no line ends
    CHECK_THROWS_WITH(reader.read_line(), Contains("no line end within 64 bytes"));
  }
  CHECK_NOTHROW(SerialLineReader({instrument.device, 9600, 0.2}));  // released on close
  CHECK_THROWS_WITH(SerialLineReader({"/dev/does-not-exist-ttyUSB9", 9600, 0.2}),
                    Contains("/dev/does-not-exist-ttyUSB9: cannot open"));
  CHECK_THROWS_AS(SerialLineReader({instrument.device, 9601, 0.2}), InputError);
  {
    SerialLineReader reader({instrument.device, 9600, 1.0});
    instrument.hang_up();
    CHECK_THROWS_WITH(reader.read_line(), Contains("hung up"));
  }
}

TEST_CASE("a serial scalar reference reads the configured column or pattern", "[sensors][scalar][serial]") {
  Instrument instrument;
  SECTION("a column in nT, with a header line skipped") {
    SerialScalarReference reference(parse_scalar_reference_spec(spec_for(instrument, "baud=9600&column=2&unit=nT")));
    instrument.send("TIME FIELD QUALITY\n120000 022195.13 99\n120001 48123.5 99\n");
    CHECK(reference.read_magnitude_uT() == Approx(22.19513).epsilon(1e-12));
    CHECK(reference.read_magnitude_uT() == Approx(48.1235).epsilon(1e-12));
    CHECK(reference.stated_sigma_uT() == Approx(1e-4));  // 0.1 nT unless the spec says otherwise
    CHECK_THAT(reference.name(), Contains(instrument.device));
  }
  SECTION("a pattern, in µT, comma-separated fields elsewhere") {
    SerialScalarReference reference(parse_scalar_reference_spec(
        spec_for(instrument, "baud=19200&unit=uT&sigma_nT=0.02&pattern=F=\\s*([0-9.]+)\\s*uT")));
    instrument.send("$STATUS,LOCK,OK\n$MAG,2026-06-01T12:00:00Z,F= 22.195130 uT,Q=9\n");
    CHECK(reference.read_magnitude_uT() == Approx(22.19513));
    CHECK(reference.stated_sigma_uT() == Approx(2e-5));
  }
  SECTION("a stream of lines without a reading, or a non-positive reading, is refused") {
    SerialScalarReference reference(parse_scalar_reference_spec(spec_for(instrument, "column=2&timeout_s=0.5")));
    // The first line after the port opens may be a tail: it is dropped, the six after it are counted.
    instrument.send("NO LOCK\nNO LOCK\nNO LOCK\nNO LOCK\nNO LOCK\nNO LOCK\nNO LOCK\n");
    CHECK_THROWS_WITH(reference.read_magnitude_uT(),
                      Contains("6 lines without a reading in column 2") && Contains("last: 'NO LOCK'"));
    instrument.send("120000 -0001.00 00\n");
    CHECK_THROWS_AS(reference.read_magnitude_uT(), HardwareError);
  }
}

TEST_CASE("scalar reference specs are checked", "[sensors][scalar]") {
  const auto serial = parse_scalar_reference_spec("serial:/dev/ttyUSB1?baud=9600");
  CHECK(serial.kind == ScalarReferenceSpec::Kind::serial);
  CHECK(serial.serial.device == "/dev/ttyUSB1");
  CHECK(serial.serial.baud == 9600);
  CHECK(serial.format.column == 1);
  CHECK(serial.format.uT_per_unit == 1e-3);
  const auto sim = parse_scalar_reference_spec("sim?noise_nT=0.05&seed=9");
  CHECK(sim.kind == ScalarReferenceSpec::Kind::sim);
  CHECK(sim.sigma_uT == Approx(5e-5));
  CHECK(sim.seed == 9);
  CHECK(parse_scalar_reference_spec("sim").sigma_uT == Approx(1e-5));
  const auto pattern = parse_scalar_reference_spec("serial:/dev/ttyS0?pattern=a&b=([0-9]+)");
  CHECK(*pattern.format.pattern == "a&b=([0-9]+)");

  CHECK_THROWS_WITH(parse_scalar_reference_spec("tcp:1.2.3.4"), Contains("must be serial:DEVICE"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyUSB1?baud=9601"),
                    Contains("not a standard serial rate"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyUSB1?column=0"), Contains("column='0'"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyUSB1?column=1.5"), Contains("whole number"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyUSB1?unit=mT"), Contains("unit='mT': nT or uT"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyUSB1?pattern=([0-9]"),
                    Contains("not a regular expression"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyUSB1?pattern=[0-9]+"), Contains("needs a group"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("serial:/dev/ttyUSB1?noise_nT=1"),
                    Contains("unknown item 'noise_nT'"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("sim?baud=9600"), Contains("unknown item 'baud'"));
  CHECK_THROWS_WITH(parse_scalar_reference_spec("sim?noise_nT"), Contains("KEY=VALUE"));
  CHECK_THROWS_AS(make_scalar_reference(sim), InputError);  // a simulated reference needs the true field
}

TEST_CASE("the simulated scalar reference is |B_true| plus its stated noise", "[sensors][scalar][sim]") {
  int calls = 0;
  const auto spec = parse_scalar_reference_spec("sim?noise_nT=0.5&seed=3");
  auto reference = make_scalar_reference(spec, [&] {
    ++calls;
    return Eigen::Vector3d(3.0, 4.0, 12.0);  // |B| = 13 µT
  });
  CHECK(reference->stated_sigma_uT() == Approx(5e-4));
  double sum = 0;
  double sum2 = 0;
  constexpr int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double d = reference->read_magnitude_uT() - 13.0;
    sum += d;
    sum2 += d * d;
  }
  CHECK(calls == n);
  CHECK(std::abs(sum / n) < 4 * 5e-4 / std::sqrt(n));
  CHECK(std::sqrt(sum2 / n) == Approx(5e-4).epsilon(0.05));
}

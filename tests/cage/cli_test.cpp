// SPDX-License-Identifier: MIT
// The real `harness` binary: cage status|set|off against a `harness sim` process, SIGINT during a hold, exit
// codes, characterize, and Debian's mbpoll talking to the simulator like to the real devices.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "cage/cage_config.hpp"
#include "common/file_text.hpp"
#include "run_process.hpp"
#include "tests/cage/sim_fixture.hpp"
#include "tests/sensors/scalar_instrument.hpp"

using hh::test::BackgroundProcess;
using hh::test::ProcessResult;
using hh::test::TempDir;

namespace {
ProcessResult run(const std::vector<std::string>& argv) { return hh::test::run_process(argv); }
}  // namespace

namespace {

const std::string harness = HARNESS_BIN_PATH;

// `harness sim` on an ephemeral port, and sim.toml rewritten to point at it.
struct SimProcess {
  TempDir dir;
  std::unique_ptr<BackgroundProcess> process;
  int port = 0;
  std::filesystem::path cage_file;  // sim.toml pointing at this simulator
  std::string rtu_link;

  explicit SimProcess(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {harness, "sim", "--listen", "127.0.0.1:0"};
    args.insert(args.end(), extra.begin(), extra.end());
    process = std::make_unique<BackgroundProcess>(args);
    REQUIRE(process->wait_for_output("serving until"));
    std::smatch m;
    const std::string out = process->out();
    REQUIRE(std::regex_search(out, m, std::regex("Modbus TCP on 127\\.0\\.0\\.1:([0-9]+)")));
    port = std::stoi(m[1]);
    if (std::regex_search(out, m, std::regex("stable link ([^;]+);"))) rtu_link = m[1];
    std::string text = hh::read_text_file(hh::cage::test::example_path("sim.toml"));
    text = std::regex_replace(text, std::regex("127\\.0\\.0\\.1:1502"), "127.0.0.1:" + std::to_string(port));
    cage_file = dir.write("cage.toml", text);
  }
  ProcessResult stop() {
    process->signal(SIGTERM);
    return process->finish();
  }
};

nlohmann::json status_json(const std::filesystem::path& cage_file) {
  const ProcessResult r = run({harness, "cage", "status", "--cage", cage_file.string(), "--json"});
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.out);
}

bool everything_off(const nlohmann::json& status) {
  for (const auto& s : status["supplies"])
    if (s["output_on"].get<bool>() || s["current_out_A"].get<double>() != 0) return false;
  for (const auto& b : status["relay_boards"])
    if (!b["closed_relays"].empty()) return false;
  return true;
}

}  // namespace

TEST_CASE("cage status, set with a hold, and off against a harness sim process", "[cage][cli]") {
  SimProcess sim;
  const auto before = status_json(sim.cage_file);
  CHECK(before["supplies"][0]["model"] == "Riden RD6006 (id 60062)");
  CHECK(before["relay_boards"][0]["polarity"]["x"] == "open");
  CHECK(everything_off(before));

  const ProcessResult set =
      run({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field=-20,30,40", "--hold", "0.3"});
  INFO(set.out << set.err);
  CHECK(set.exit_code == 0);
  CHECK(set.out.find("set point [-20.000, 30.000, 40.000] µT") != std::string::npos);
  CHECK(set.out.find("polarity -") != std::string::npos);  // x needs negative current here
  CHECK(set.out.find("de-energised: outputs off, relays open") != std::string::npos);
  CHECK(everything_off(status_json(sim.cage_file)));

  const ProcessResult off = run({harness, "cage", "off", "--cage", sim.cage_file.string()});
  CHECK(off.exit_code == 0);
  CHECK(off.out.find("relays 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11 open (read back)") != std::string::npos);
  CHECK(sim.stop().exit_code == 128 + SIGTERM);
}

TEST_CASE("SIGINT during a hold de-energises and exits 130", "[cage][cli][signal]") {
  SimProcess sim;
  BackgroundProcess set({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "10,20,30"});
  REQUIRE(set.wait_for_output("holding until SIGINT/SIGTERM"));
  const auto during = status_json(sim.cage_file);
  CHECK(during["supplies"][2]["output_on"] == true);
  CHECK(during["relay_boards"][0]["polarity"]["z"] == "positive");
  set.signal(SIGINT);
  const ProcessResult r = set.finish();
  INFO(r.out << r.err);
  CHECK(r.exit_code == 130);
  CHECK(r.term_signal == 0);  // it exited 130 after its safe stop; SIGINT did not kill it
  CHECK(r.err.find("safe stop (hold interrupted): outputs off, relays open") != std::string::npos);
  CHECK(everything_off(status_json(sim.cage_file)));
  sim.stop();
}

TEST_CASE("SIGHUP (the terminal closed) during a hold de-energises and exits 129", "[cage][cli][signal]") {
  SimProcess sim;
  BackgroundProcess set({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "10,20,30"});
  REQUIRE(set.wait_for_output("holding until"));
  set.signal(SIGHUP);
  const ProcessResult r = set.finish();
  INFO(r.out << r.err);
  CHECK(r.exit_code == 128 + SIGHUP);
  CHECK(r.term_signal == 0);  // handled: an exit with 129, not a death by SIGHUP
  CHECK(r.err.find("safe stop (hold interrupted): outputs off, relays open") != std::string::npos);
  CHECK(everything_off(status_json(sim.cage_file)));
  sim.stop();
}

TEST_CASE("a reader that goes away (cage set | head -c 1) does not leave the coils on", "[cage][cli][signal]") {
  SimProcess sim;
  // bash: the harness's own exit status, not head's. The events on stderr go to the pipe too: head has gone
  // before the polarity switch, where a SIGPIPE death (141) left the relays closed.
  const ProcessResult r = run({"/bin/bash", "-c",
                               fmt::format("'{}' cage set --cage '{}' --field=-20,30,40 --hold 0.3 2>&1 | head -c 1; "
                                           "exit ${{PIPESTATUS[0]}}",
                                           harness, sim.cage_file.string())});
  INFO(r.out << r.err);
  CHECK(r.exit_code != 128 + SIGPIPE);
  CHECK(r.exit_code <= 1);
  CHECK(everything_off(status_json(sim.cage_file)));
  sim.stop();
}

TEST_CASE("cage set, cage off, characterize and doctor whose reader has gone: coils off, the command's own exit",
          "[cage][cli][signal][lost-output]") {
  // Issue 24: a write to a pipe whose reader has gone threw (fmt::print), and main's handler threw again while
  // printing it: SIGABRT. `cage off` and the others died of SIGPIPE (141) where it was not ignored.
  SimProcess sim;
  using hh::test::run_with_dead_output;
  const std::string cage_file = sim.cage_file.string();
  SECTION("cage set: held, de-energised, exit 0") {
    const ProcessResult set = run_with_dead_output(
        {harness, "cage", "set", "--cage", cage_file, "--field=-20,30,40", "--hold", "0.3"}, true);
    CHECK(set.term_signal == 0);
    CHECK(set.exit_code == 0);
    CHECK(everything_off(status_json(sim.cage_file)));
  }
  SECTION("cage set stopped by SIGINT after its reader went away: 130, off") {
    BackgroundProcess set({harness, "cage", "set", "--cage", cage_file, "--field", "10,20,30"});
    REQUIRE(set.wait_for_output("holding until"));
    set.close_output();
    set.signal(SIGINT);
    const ProcessResult r = set.finish();
    CHECK(r.term_signal == 0);
    CHECK(r.exit_code == 130);
    CHECK(everything_off(status_json(sim.cage_file)));
  }
  SECTION("cage off after a crash: every device off, exit 0 (not 141)") {
    BackgroundProcess set({harness, "cage", "set", "--cage", cage_file, "--field", "10,20,30"});
    REQUIRE(set.wait_for_output("holding until"));
    set.signal(SIGKILL);  // a crash: the coils stay on
    (void)set.finish();
    CHECK_FALSE(everything_off(status_json(sim.cage_file)));
    const ProcessResult off = run_with_dead_output({harness, "cage", "off", "--cage", cage_file});
    INFO(off.err);
    CHECK(off.term_signal == 0);
    CHECK(off.exit_code == 0);
    CHECK(everything_off(status_json(sim.cage_file)));
  }
  SECTION("characterize: fitted and written, exit 0") {
    TempDir dir;
    const std::string out = dir.path() + "/characterized.toml";
    const ProcessResult r =
        run_with_dead_output({harness, "characterize", "--cage", hh::cage::test::example_path("sim.toml"),
                              "--reference", "sim", "--samples", "3", "--out", out},
                             true);
    CHECK(r.term_signal == 0);
    CHECK(r.exit_code == 0);
    CHECK(hh::cage::load_cage_config(out).name == hh::cage::test::example_config().name);
  }
  SECTION("doctor: its checklist is its product, lost: exit 1, said on stderr") {
    const ProcessResult r =
        run_with_dead_output({harness, "doctor", "--sim", "--cage", hh::cage::test::example_path("sim.toml")});
    CHECK(r.term_signal == 0);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("standard output could not be written whole") != std::string::npos);
  }
  sim.stop();
}

TEST_CASE("cage status as a table while relays are closed", "[cage][cli]") {
  SimProcess sim;
  BackgroundProcess set({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "10,20,30"});
  REQUIRE(set.wait_for_output("holding until"));
  const ProcessResult r = run({harness, "cage", "status", "--cage", sim.cage_file.string()});
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  const auto closed = status_json(sim.cage_file)["relay_boards"][0]["closed_relays"];
  REQUIRE(closed.size() == 6);  // one pair per axis
  std::vector<int> numbers;
  for (const auto& n : closed) numbers.push_back(n.get<int>());
  CHECK(r.out.find(fmt::format("closed relays [{}]; polarity: x negative, y positive, z positive",
                               fmt::join(numbers, ", "))) != std::string::npos);
  set.signal(SIGINT);
  CHECK(set.finish().exit_code == 130);
  sim.stop();
}

TEST_CASE("a bus that goes away during a hold: safe stop attempted, exit 4", "[cage][cli]") {
  SimProcess sim;
  BackgroundProcess set({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "10,20,30"});
  REQUIRE(set.wait_for_output("holding until"));
  const auto t0 = std::chrono::steady_clock::now();
  sim.stop();  // the whole gateway disappears
  const ProcessResult r = set.finish();
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(r.out << r.err);
  CHECK(r.exit_code == 4);
  CHECK(r.err.find("hardware failure") != std::string::npos);
  // It says so plainly, once per supply: one safe stop, its failure printed once (not as an event too, and not
  // again by a second stop when the cage is closed).
  for (const std::string axis : {"x", "y", "z"}) {
    const std::string text =
        "the coil of axis " + axis + " may still carry current; switch supply " + axis + " off by hand";
    std::size_t n = 0;
    for (auto at = r.err.find(text); at != std::string::npos; at = r.err.find(text, at + 1)) ++n;
    CHECK(n == 1);
  }
  CHECK(r.err.find("cage closed") == std::string::npos);
  // Promptly: the hold's failed poll with its retries, then one attempt per device once the bus is known gone
  // (it took 12 s when every device was retried, twice). Wall time, on a loaded machine.
  CHECK(took_s < 4.0);
}

TEST_CASE("exit 2 for bad configuration and usage, with file:line and key", "[cage][cli]") {
  TempDir dir;
  const std::string good = hh::read_text_file(hh::cage::test::example_path("sim.toml"));
  const std::string file = dir.write(
      "bad.toml", std::regex_replace(good, std::regex("coil_resistance_ohm = 3.2"), "coil_resistance_ohm = -3.2"));
  const auto line =
      1 + std::count(good.begin(), good.begin() + static_cast<long>(good.find("coil_resistance_ohm = 3.2")), '\n');
  const ProcessResult r = run({harness, "cage", "status", "--cage", file});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find(fmt::format("{}:{}: key 'axes.y.coil_resistance_ohm': must be > 0", file, line)) !=
        std::string::npos);

  // Refused before connecting (nothing listens on this file's port): z would need 3.23 A.
  const std::filesystem::path low =
      dir.write("low.toml", std::regex_replace(good, std::regex("max_current_A = 4.0"), "max_current_A = 2.0"));
  const ProcessResult field = run({harness, "cage", "set", "--cage", low.string(), "--field", "0,0,149"});
  CHECK(field.exit_code == 2);
  const hh::cage::CageConfig config = hh::cage::test::example_config();
  const Eigen::Vector3d needed =
      config.coil_matrix_uT_per_A.inverse() * (Eigen::Vector3d(0, 0, 149) - *config.given_ambient_uT);
  CHECK(field.err.find(fmt::format("axis z needs {:+.4f} A, beyond max_current_A = 2 A ({}:", needed.z(),
                                   low.string())) != std::string::npos);

  CHECK(run({harness, "cage", "set", "--cage", file}).exit_code == 2);   // --field missing
  CHECK(run({harness, "sim", "--listen", "0.0.0.0:0"}).exit_code == 2);  // not loopback, no --bind-any
  const ProcessResult fault = run({harness, "sim", "--listen", "127.0.0.1:0", "--fault", "kind=no_reply,target=w"});
  CHECK(fault.exit_code == 2);
  CHECK(fault.err.find("key 'target'") != std::string::npos);
  const ProcessResult ref =
      run({harness, "characterize", "--cage", hh::cage::test::example_path("sim.toml"), "--reference", "rm3100"});
  CHECK(ref.exit_code == 2);
  CHECK(ref.err.find("needs its calibration in the cage frame") != std::string::npos);
}

TEST_CASE("a supply that stays silent: exit 4 after the safe stop", "[cage][cli][fault]") {
  SimProcess sim({"--fault", "kind=no_reply,target=y,after_requests=6,count=0"});
  std::string text = hh::read_text_file(sim.cage_file);
  text = std::regex_replace(text, std::regex("response_timeout_s = 0.25"), "response_timeout_s = 0.05");
  std::ofstream(sim.cage_file) << text;
  const ProcessResult r =
      run({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "10,20,30", "--hold", "1"});
  INFO(r.out << r.err);
  CHECK(r.exit_code == 4);
  CHECK(r.err.find("supply y") != std::string::npos);
  CHECK(r.err.find("no valid reply") != std::string::npos);
  sim.stop();
}

namespace {

// A total-field instrument in the cage served by `sim`: tests/sensors/scalar_instrument.py reading the supplies'
// output currents and relays over Modbus, |B| of a cage whose coil constants are `scale` times the file's.
std::unique_ptr<hh::test::ScalarInstrument> instrument_in(const SimProcess& sim, double rate_hz, double scale,
                                                          double noise_nT = 0) {
  return std::make_unique<hh::test::ScalarInstrument>(
      std::vector<std::string>{"--rate", fmt::format("{}", rate_hz), "--cage", sim.cage_file.string(), "--modbus",
                               fmt::format("127.0.0.1:{}", sim.port), "--scale", fmt::format("{}", scale),
                               "--noise-nT", fmt::format("{}", noise_nT)});
}

std::string gem_reference(const hh::test::ScalarInstrument& instrument) {
  return "scalar:serial:" + instrument.device() + "?column=2&quality_column=3&min_quality=50&sigma_nT=0.1";
}

}  // namespace

TEST_CASE("characterize against a serial scalar instrument written independently recovers its cage",
          "[cage][cli][characterize][scalar][instrument]") {
  // Issue 24: at 5 Hz with column=2 the tail of a line cut by the flush was averaged (a quality 99 as 99 nT),
  // and a reading whose window began while the coils ramped was used. The instrument here counts over its whole
  // period, sends its lines in two pieces, and sees a cage whose coil constants are 0.2 % above the file's.
  SimProcess sim;
  const auto instrument = instrument_in(sim, 5, 1.002);
  instrument->command("SPLIT 30");
  TempDir dir;
  const std::string out = dir.path() + "/characterized.toml";
  const ProcessResult r = run({harness, "characterize", "--cage", sim.cage_file.string(), "--reference",
                               gem_reference(*instrument), "--samples", "2", "--out", out});
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const hh::cage::CageConfig written = hh::cage::load_cage_config(out);
  const hh::cage::CageConfig configured = hh::cage::load_cage_config(sim.cage_file);
  for (int j = 0; j < 3; ++j) {
    const double ratio = written.coil_matrix_uT_per_A.col(j).norm() / configured.coil_matrix_uT_per_A.col(j).norm();
    CHECK(ratio == Approx(1.002).margin(0.0006));
  }
  CHECK(everything_off(status_json(sim.cage_file)));
  sim.stop();
}

TEST_CASE("a characterisation that does not describe its readings is refused, exit 3, nothing written",
          "[cage][cli][characterize][scalar][instrument]") {
  // Issue 24: `characterize --out` wrote coil constants of 37 000 µT/A (chi2 2.9e18) with exit 0, a file that
  // loads and drives the cage. Here the instrument's readings scatter by 3 µT about the cage's |B|; its output
  // goes nowhere (a dead pipe: issue 24 too).
  SimProcess sim;
  const auto instrument = instrument_in(sim, 5, 1.0, 3000);
  TempDir dir;
  const std::string out = dir.path() + "/characterized.toml";
  const ProcessResult r =
      hh::test::run_with_dead_output({harness, "characterize", "--cage", sim.cage_file.string(), "--reference",
                                      gem_reference(*instrument), "--samples", "2", "--out", out});
  INFO(r.err);
  CHECK(r.term_signal == 0);
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err,
             Catch::Matchers::Contains("is refused, nothing written") && Catch::Matchers::Contains("residual RMS"));
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK(everything_off(status_json(sim.cage_file)));
  sim.stop();
}

TEST_CASE("characterize --out is checked before anything is energised", "[cage][cli][characterize]") {
  // Nothing listens on this cage's port and no such serial device exists: a check made after connecting or
  // after opening the reference would end in exit 4, not 2.
  TempDir dir;
  const std::string nowhere =
      dir.write("nowhere.toml", std::regex_replace(hh::read_text_file(hh::cage::test::example_path("sim.toml")),
                                                   std::regex("127\\.0\\.0\\.1:1502"), "127.0.0.1:9"));
  const std::string samples = dir.write("samples.csv", "x,y,z\n1,2,3\n");
  std::filesystem::create_directories(dir.path() + "/adir");
  for (const auto& reference : {std::string("scalar:serial:/dev/no-such-tty?column=2"), std::string("sim")}) {
    for (const auto& [out, says] : std::vector<std::pair<std::string, std::string>>{
             {samples, "exists and is not a cage configuration"},
             {dir.path() + "/adir", "is a directory"},
             {dir.path() + "/missing/cage.toml", "no directory"},
             {"/proc/version", "exists and is not a cage configuration"}}) {
      INFO(reference << " --out " << out);
      const ProcessResult r = run({harness, "characterize", "--cage",
                                   reference == "sim" ? hh::cage::test::example_path("sim.toml") : nowhere,
                                   "--reference", reference, "--out", out});
      CHECK(r.exit_code == 2);
      CHECK(r.err.find("--out '" + out + "': " + says) != std::string::npos);
    }
  }
  CHECK(hh::read_text_file(samples) == "x,y,z\n1,2,3\n");  // untouched
}

TEST_CASE("characterize against the simulator writes a configuration that loads", "[cage][cli][characterize]") {
  TempDir dir;
  const std::filesystem::path out = std::filesystem::path(dir.path()) / "characterized.toml";
  const ProcessResult r = run({harness, "characterize", "--cage", hh::cage::test::example_path("sim.toml"),
                               "--reference", "sim", "--out", out.string(), "--samples", "10"});
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("21 points") != std::string::npos);
  const hh::cage::CageConfig c = hh::cage::load_cage_config(out);
  CHECK(c.coil_matrix_sigma_uT_per_A.has_value());
  CHECK(c.axes[0].endpoint.text() == "tcp:127.0.0.1:1502?unit=1");  // the rest of the file is untouched
  // The default simulation offsets the ambient by (0.35, -0.25, 0.15) µT: the fit finds it.
  CHECK(std::abs(c.given_ambient_uT->x() - (17.9 + 0.35)) < 0.01);
  CHECK(std::abs(c.given_ambient_uT->y() - (-2.5 - 0.25)) < 0.01);
  CHECK(std::abs(c.given_ambient_uT->z() - (-13.7 + 0.15)) < 0.01);
}

TEST_CASE("ambient = \"model\" is evaluated with the bundled WMM2025 and simulated as the lab field",
          "[cage][cli][characterize]") {
  TempDir dir;
  std::string text = hh::read_text_file(hh::cage::test::example_path("sim.toml"));
  text = std::regex_replace(text, std::regex("ambient_uT = \\[17.9, -2.5, -13.7\\]"),
                            "ambient = \"model\"\n\n[coil.ambient_model]\nlatitude_deg = -34.9067\nlongitude_deg = "
                            "-57.9456\nheight_m = 20\ndate = \"2026-06-01\"");
  const std::string cage_file = dir.write("model.toml", text);
  const ProcessResult field = run({harness, "field", "--lat", "-34.9067", "--lon", "-57.9456", "--height", "20",
                                   "--time", "2026-06-01", "--json"});
  REQUIRE(field.exit_code == 0);
  const auto ned = nlohmann::json::parse(field.out);
  const ProcessResult r = run({harness, "characterize", "--cage", cage_file, "--reference", "sim", "--samples", "5"});
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("model wmm2025 gives [") != std::string::npos);
  // Without --out, the new [coil] and [uncertainty] tables are printed, each from its header line.
  CHECK_THAT(r.out, Catch::Matchers::Contains("\n[coil]\n") && Catch::Matchers::Contains("\n[uncertainty]\n"));
  // X north, Z down (the defaults): the ambient is the model's (north, east, down), plus the simulated offset.
  std::smatch m;
  REQUIRE(std::regex_search(
      r.out, m, std::regex("ambient \\(µT\\): \\[([-0-9.]+) ±[0-9.]+, ([-0-9.]+) ±[0-9.]+, ([-0-9.]+) ±")));
  CHECK(std::stod(m[1]) == Approx(ned["north_nT"].get<double>() / 1000 + 0.35).margin(0.01));
  CHECK(std::stod(m[2]) == Approx(ned["east_nT"].get<double>() / 1000 - 0.25).margin(0.01));
  CHECK(std::stod(m[3]) == Approx(ned["down_nT"].get<double>() / 1000 + 0.15).margin(0.01));
  // A date outside WMM2025's validity is refused before anything is energised, naming the key.
  const std::string late = dir.write("late.toml", std::regex_replace(text, std::regex("2026-06-01"), "2031-01-01"));
  const ProcessResult refused = run({harness, "cage", "set", "--cage", late, "--field", "0,0,0"});
  CHECK(refused.exit_code == 2);
  CHECK(refused.err.find("key 'coil.ambient_model'") != std::string::npos);
}

TEST_CASE("mbpoll reads and writes the simulated devices like the real ones", "[cage][cli][mbpoll]") {
  if (std::system("command -v mbpoll > /dev/null 2>&1") != 0) {
    WARN("mbpoll not installed (scripts/deps.sh installs it): skipped");
    return;
  }
  SimProcess sim({"--rtu"});
  const std::string port = std::to_string(sim.port);
  // Riden register 0: the model code, 60062 for an RD6006 (mbpoll prints [0]: 60062 (-5474)).
  const ProcessResult id =
      run({"/usr/bin/mbpoll", "-m", "tcp", "-p", port, "-a", "1", "-0", "-r", "0", "-c", "4", "-1", "127.0.0.1"});
  INFO(id.out << id.err);
  REQUIRE(id.exit_code == 0);
  CHECK(id.out.find("[0]: \t60062") != std::string::npos);
  CHECK(id.out.find("[3]: \t140") != std::string::npos);  // firmware 1.40
  // Write I_SET (register 9) = 1234 (1.234 A) on unit 2 and read it back.
  CHECK(run({"/usr/bin/mbpoll", "-m", "tcp", "-p", port, "-a", "2", "-0", "-r", "9", "-1", "127.0.0.1", "1234"})
            .exit_code == 0);
  const ProcessResult back =
      run({"/usr/bin/mbpoll", "-m", "tcp", "-p", port, "-a", "2", "-0", "-r", "8", "-c", "2", "-1", "127.0.0.1"});
  CHECK(back.out.find("[9]: \t1234") != std::string::npos);
  // The relay board: coils (FC 0x01) on unit 10, all open.
  const ProcessResult relays = run({"/usr/bin/mbpoll", "-m", "tcp", "-p", port, "-a", "10", "-0", "-t", "0", "-r",
                                    "0", "-c", "4", "-1", "127.0.0.1"});
  CHECK(relays.exit_code == 0);
  CHECK(relays.out.find("[3]: \t0") != std::string::npos);
  // A unit the gateway cannot reach: exception 0x0B (gateway target device failed to respond).
  const ProcessResult missing =
      run({"/usr/bin/mbpoll", "-m", "tcp", "-p", port, "-a", "7", "-0", "-r", "0", "-1", "127.0.0.1"});
  CHECK(missing.err.find("Target device failed to respond") != std::string::npos);
  // The same bus as Modbus RTU on the pty.
  REQUIRE(!sim.rtu_link.empty());
  const ProcessResult rtu = run({"/usr/bin/mbpoll", "-m", "rtu", "-b", "115200", "-P", "none", "-a", "3", "-0", "-r",
                                 "0", "-c", "1", "-1", sim.rtu_link});
  INFO(rtu.out << rtu.err);
  CHECK(rtu.exit_code == 0);
  CHECK(rtu.out.find("[0]: \t60062") != std::string::npos);
  sim.stop();
}

TEST_CASE("every cage command documents its options in --help", "[cage][cli]") {
  for (const auto& [command, options] : std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>>{
           {{"cage", "status"}, {"--cage", "--json"}},
           {{"cage", "set"}, {"--cage", "--field", "--hold"}},
           {{"cage", "off"}, {"--cage"}},
           {{"characterize"}, {"--cage", "--reference", "--out", "--samples", "--sim-config", "--seed"}},
           {{"sim"},
            {"--cage", "--listen", "--rtu", "--rtu-link", "--bind-any", "--faults", "--fault", "--sim-config"}}}) {
    std::vector<std::string> args = {harness};
    args.insert(args.end(), command.begin(), command.end());
    args.push_back("--help");
    const ProcessResult r = run(args);
    CHECK(r.exit_code == 0);
    for (const auto& option : options) CHECK(r.out.find(option) != std::string::npos);
  }
}

TEST_CASE("one process per cage: a second cage set or cage off is refused with the holder's PID",
          "[cage][cli][lock]") {
  SimProcess sim;
  BackgroundProcess first({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "10,20,30"});
  REQUIRE(first.wait_for_output("holding until"));
  const auto held = status_json(sim.cage_file);
  REQUIRE(held["supplies"][2]["output_on"] == true);
  const std::string pid = fmt::format("PID {}", first.pid());

  // Over TCP nothing else stopped it: the second process identified the supplies, ramped down what it found
  // (the first one's coils) and took them over; the first then failed, blaming the front panel.
  const ProcessResult second =
      run({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "-10,0,0", "--hold", "0.2"});
  INFO(second.out << second.err);
  CHECK(second.exit_code == 2);
  CHECK(second.err.find(pid) != std::string::npos);
  CHECK(second.err.find("one process per cage") != std::string::npos);
  // The holder's coils were not touched: the same currents, the same relays.
  const auto after = status_json(sim.cage_file);
  for (int i = 0; i < 3; ++i) {
    CHECK(after["supplies"][i]["output_on"] == true);
    CHECK(after["supplies"][i]["current_set_A"] == held["supplies"][i]["current_set_A"]);
  }
  CHECK(after["relay_boards"][0]["closed_relays"] == held["relay_boards"][0]["closed_relays"]);

  // cage off leaves a live holder alone too, and says how to stop it.
  const ProcessResult off = run({harness, "cage", "off", "--cage", sim.cage_file.string()});
  CHECK(off.exit_code == 2);
  CHECK(off.err.find(pid) != std::string::npos);
  CHECK(off.err.find(fmt::format("kill -INT {}", first.pid())) != std::string::npos);
  CHECK(status_json(sim.cage_file)["supplies"][2]["output_on"] == true);

  first.signal(SIGINT);
  const ProcessResult ended = first.finish();
  INFO(ended.err);
  CHECK(ended.exit_code == 130);  // its own safe stop, undisturbed
  CHECK(everything_off(status_json(sim.cage_file)));
  // Once it is gone the cage is free.
  CHECK(run({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "-10,0,0", "--hold", "0.1"})
            .exit_code == 0);
  sim.stop();
}

TEST_CASE("cage off after the holder was killed takes its stale lock; --force overrides a live one",
          "[cage][cli][lock]") {
  SimProcess sim;
  {
    BackgroundProcess killed({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "10,20,30"});
    REQUIRE(killed.wait_for_output("holding until"));
    killed.signal(SIGKILL);  // the coils stay on, the lock file stays with its PID
    CHECK(killed.finish().exit_code == 128 + SIGKILL);
  }
  REQUIRE(status_json(sim.cage_file)["supplies"][2]["output_on"] == true);
  const ProcessResult off = run({harness, "cage", "off", "--cage", sim.cage_file.string()});
  INFO(off.out << off.err);
  CHECK(off.exit_code == 0);
  CHECK(everything_off(status_json(sim.cage_file)));

  BackgroundProcess hung({harness, "cage", "set", "--cage", sim.cage_file.string(), "--field", "10,20,30"});
  REQUIRE(hung.wait_for_output("holding until"));
  hung.signal(SIGSTOP);  // a harness that hangs with the coils on
  const ProcessResult forced = run({harness, "cage", "off", "--cage", sim.cage_file.string(), "--force"});
  INFO(forced.out << forced.err);
  CHECK(forced.exit_code == 0);
  CHECK(forced.err.find(fmt::format("held by PID {}", hung.pid())) != std::string::npos);
  CHECK(everything_off(status_json(sim.cage_file)));
  hung.signal(SIGCONT);
  CHECK(hung.finish().exit_code == 4);  // it finds its outputs off and stops with a fault
  sim.stop();
}

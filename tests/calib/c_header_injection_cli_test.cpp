// SPDX-License-Identifier: MIT
// `harness calibration export --format c` against hostile text (issue 24): a samples path, version and
// date strings, a results.json sensor name and the calibration file's own path that hold "*/", newlines,
// quotes, trigraphs, backslashes and control bytes. Each header is compiled by the system C compiler; the
// preprocessor's macros (cc -dM) and the object's symbols (nm) must be the documented ones only, and
// NAME_provenance() must return the hostile text exactly. Before the fix, the text went raw into a comment: a
// path `data*/ int injected = 1; /* .csv` defined a symbol in flight software.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "run_process.hpp"

using Catch::Matchers::Contains;
using hh::test::run_harness;
using hh::test::run_process;
using hh::test::TempDir;
namespace fs = std::filesystem;

namespace {

const char* kMatrix = R"("Kc": [[1.01, 0.002, -0.003], [0.001, 0.99, 0.004], [0.0, -0.002, 1.02]],
  "bc": [1.5, -2.25, 0.75])";

// The names a header for --name cal may define, and the macros.
const std::set<std::string> kDocumented = {"cal_Kc", "cal_bc", "cal_apply", "cal_apply_f", "cal_provenance"};
const std::set<std::string> kMacros = {"CAL_CALIBRATION_H"};

std::set<std::string> macros_of(const std::string& file) {
  const auto r = run_process({"/usr/bin/cc", "-std=c99", "-E", "-dM", "-x", "c", file});
  REQUIRE(r.exit_code == 0);
  std::set<std::string> names;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string define, name;
    words >> define >> name;
    names.insert(name.substr(0, name.find('(')));
  }
  return names;
}

struct Compiled {
  std::set<std::string> defined;    // symbols the object defines (any type), the test's own `use` left out
  std::set<std::string> undefined;  // symbols it needs from elsewhere
  std::string provenance;           // what cal_provenance() returned
};

// Compiles a program that includes the header and uses every documented name, as flight software would (C99,
// -pedantic, warnings as errors), lists its object's symbols and runs it.
Compiled compile(const TempDir& dir, const std::string& header) {
  const std::string program = dir.write("use.c", fmt::format(R"(#include "{}"
#include <stdio.h>
int use(void);
int use(void) {{
  const double r[3] = {{1, 2, 3}};
  const float rf[3] = {{1, 2, 3}};
  double h[3];
  float hf[3];
  cal_apply(r, h);
  cal_apply_f(rf, hf);
  return (int)(h[0] + hf[0] + cal_Kc[0][0] + cal_bc[0]);
}}
int main(void) {{
  fputs(cal_provenance(), stdout);
  return use() == 0;
}}
)",
                                                             header));
  const std::string object = dir.path() + "/use.o";
  const auto cc = run_process(
      {"/usr/bin/cc", "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O0", "-c", "-o", object, program});
  INFO(cc.err);
  REQUIRE(cc.exit_code == 0);
  const auto nm = run_process({"/usr/bin/nm", object});
  REQUIRE(nm.exit_code == 0);
  Compiled out;
  std::istringstream in(nm.out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    if (w.size() == 2 && (w[0] == "U" || w[0] == "w")) out.undefined.insert(w[1]);
    if (w.size() == 3 && w[2] != "use" && w[2] != "main") out.defined.insert(w[2]);
  }
  const std::string exe = dir.path() + "/use";
  REQUIRE(run_process({"/usr/bin/cc", "-o", exe, object}).exit_code == 0);
  out.provenance = run_process({exe}).out;
  return out;
}

// Exports `calibration` (with `extra` options) as cal.h and checks it.
void check_header(const TempDir& dir, const std::string& calibration, const std::vector<std::string>& extra,
                  const std::vector<std::string>& exact_texts) {
  const std::string header = dir.path() + "/cal.h";
  std::vector<std::string> args = {"calibration", "export", calibration, "--format", "c",
                                   "--name",      "cal",    "--out",     header};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = run_harness(args);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string empty = dir.write("empty.c", "");
  std::set<std::string> added;
  const auto before = macros_of(empty), after = macros_of(header);
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::inserter(added, added.end()));
  CHECK(added == kMacros);
  const Compiled c = compile(dir, header);
  CHECK(c.defined == kDocumented);
  CHECK(c.undefined == std::set<std::string>{"fputs", "stdout"});  // main's own, nothing the header brought in
  for (const auto& text : exact_texts) CHECK_THAT(c.provenance, Contains(text));
}

}  // namespace

TEST_CASE("a C header made from hostile text defines only its documented names and keeps the text exact",
          "[calib][cli][c-header]") {
  TempDir dir;
  SECTION("a samples path holding a comment's end, code and a newline (a real calibrate run)") {
    const std::string path = dir.path() + "/data*/ int injected = 1; /* \n#include </etc/passwd>\n.csv";
    fs::create_directories(fs::path(path).parent_path());
    std::string csv = "x,y,z\n";
    for (int i = 0; i < 60; ++i) {
      const double a = 0.7 * i, b = 0.31 * i;
      csv += fmt::format("{},{},{}\n", 40 * std::cos(a) * std::cos(b) + 1.5, 41 * std::sin(a) * std::cos(b) - 2,
                         39 * std::sin(b) + 0.5);
    }
    std::ofstream(path) << csv;
    const auto cal = run_harness({"calibrate", path, "--json"});
    INFO(cal.err);
    REQUIRE(cal.exit_code == 0);
    const std::string json = dir.write("cal.json", cal.out);
    check_header(dir, json, {}, {"samples: " + path + ", SHA-256 "});
  }
  SECTION("version, revision and date strings, and an input file with a quote") {
    const std::string version = "1.0 */ int version_injected = 2; /*";
    const std::string revision = "abc\\\n#define double float\n?\?/";
    const std::string date = "2026-01-01 */ static int date_injected(void) { return 3; } /*";
    const std::string input = "x\"; int quoted = 4; const char* s = \"\x1b[31m\x7f\t\r";
    nlohmann::json j = nlohmann::json::parse(std::string("{") + kMatrix + "}");
    j["software_version"] = version;
    j["git_revision"] = revision;
    j["created_utc"] = date;
    j["input"] = {{"file", input}, {"sha256", "?\?/ */ #define SHA 1"}};
    check_header(dir, dir.write("hostile.json", j.dump()), {},
                 {"software: harness " + version + ", git revision " + revision + "\n", "calibrated: " + date + "\n",
                  "samples: " + input + ", SHA-256 ?\?/ */ #define SHA 1\n"});
  }
  SECTION("a model that is no model name is refused, nothing written (the model is a word, never free text)") {
    nlohmann::json j = nlohmann::json::parse(std::string("{") + kMatrix + "}");
    j["model"] = "full */\n#include </etc/passwd>\n/* ";
    const std::string header = dir.path() + "/refused.h";
    const auto r = run_harness({"calibration", "export", dir.write("model.json", j.dump()), "--format", "c", "--name",
                                "cal", "--out", header});
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains("model.json: key 'model'"));
    CHECK_FALSE(fs::exists(header));
  }
  SECTION("a results.json sensor name and the calibration file's own path") {
    const std::string sensor = "rm*/\nint sensor_injected = 5;\n/*";
    const fs::path where = fs::path(dir.path()) / "runs*/ int path_injected = 6; /*";
    fs::create_directories(where);
    nlohmann::json j;
    j["run"] = {{"software_version", "0.1.0 */ int run_version = 7; /*"},
                {"git_revision", "deadbeef"},
                {"started_utc", "2026-12-01T00:00:00Z */ int started = 8; /*"}};
    j["sensors"][sensor]["calibration"]["vector"] = nlohmann::json::parse(std::string("{") + kMatrix + "}");
    const std::string results = (where / "results.json").string();
    std::ofstream(results) << j.dump();
    check_header(dir, results, {"--sensor", sensor},
                 {"calibration file: " + results + " (sensors." + sensor + ".calibration.vector), SHA-256 ",
                  "calibrated: 2026-12-01T00:00:00Z */ int started = 8; /*\n"});
  }
}

TEST_CASE("calibration export --name must be a C identifier prefix, named when refused", "[calib][cli][c-header]") {
  TempDir dir;
  const std::string cal = dir.write("cal.json", std::string("{") + kMatrix + "}");
  const std::vector<std::string> names = {
      "rm*/x", "1abc", "", "a b", "__reserved", "_Reserved", std::string(41, 'a'), "x\x1b[2J"};
  for (const std::string& name : names) {
    const auto r = run_harness({"calibration", "export", cal, "--format", "c", "--name", name});
    INFO(name);
    CHECK(r.exit_code == 2);
    // An empty value is refused before the export sees it, as for every option.
    CHECK_THAT(r.err, Contains(name.empty() ? "--name: an empty value" : "must be a C identifier"));
    CHECK(r.err.find('\x1b') == std::string::npos);  // the value echoed escaped
  }
  CHECK(run_harness({"calibration", "export", cal, "--format", "c", "--name", "_ok_1"}).exit_code == 0);
}

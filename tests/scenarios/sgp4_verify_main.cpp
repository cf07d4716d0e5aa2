// SPDX-License-Identifier: MIT
// The states of this project's SGP4 over Vallado's verification cases, for tests/scenarios/independent/
// sgp4_against_python.py to compare with python-sgp4. Reads a file in the form of Vallado's SGP4-VER.TLE (line 2
// carries the case's start, stop and step in minutes after column 69) and prints, for each case, the times Vallado's
// verification program visits: 0, then start, start + step, ... while ≤ stop (0 not twice), then stop, ending the
// case at the first error. Each case starts with a line "case INDEX CATALOGUE_NUMBER" (INDEX from 1, in file
// order), then one line per time:
//   MINUTES ERROR X_KM Y_KM Z_KM VX_KM_S VY_KM_S VZ_KM_S      (17 significant digits, TEME)
// A case whose TLE this project refuses (a bad checksum, say) prints "refused MESSAGE" as its only line.
//   sgp4_verify FILE [--fix-checksums]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "common/errors.hpp"
#include "scenarios/sgp4.hpp"
#include "scenarios/tle.hpp"

namespace {

void print(double t, const hh::scenarios::Sgp4State& s) {
  const auto& r = s.position_teme_km;
  const auto& v = s.velocity_teme_km_s;
  fmt::print("{:.17g} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", t, static_cast<int>(s.error), r.x(),
             r.y(), r.z(), v.x(), v.y(), v.z());
}

std::string with_checksum(std::string line) {
  line[68] = static_cast<char>('0' + hh::scenarios::tle_checksum(line));
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sgp4_verify FILE [--fix-checksums]\n");
    return 2;
  }
  const bool fix = argc > 2 && std::string(argv[2]) == "--fix-checksums";
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "sgp4_verify: cannot open %s\n", argv[1]);
    return 2;
  }
  std::string line, line1;
  int index = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '1') {
      line1 = line;
      continue;
    }
    if (line[0] != '2' || line.size() < 69) continue;
    double start = 0, stop = 0, step = 0;
    if (std::sscanf(line.c_str() + 69, "%lf %lf %lf", &start, &stop, &step) != 3) {
      std::fprintf(stderr, "sgp4_verify: no start, stop, step after column 69: %s\n", line.c_str());
      return 2;
    }
    std::string l1 = line1.substr(0, 69), l2 = line.substr(0, 69);
    if (fix) {
      l1 = with_checksum(l1);
      l2 = with_checksum(l2);
    }
    fmt::print("case {} {}\n", ++index, l1.substr(2, 5));
    hh::scenarios::Tle tle;
    try {
      tle = hh::scenarios::parse_tle(l1, l2, "SGP4-VER");
    } catch (const hh::InputError& e) {
      fmt::print("refused {}\n", e.what());
      continue;
    }
    const hh::scenarios::Sgp4 sgp4(tle);
    auto visit = [&](double t) {
      const auto s = sgp4.at(t);
      print(t, s);
      return s.error == hh::scenarios::Sgp4Error::none;
    };
    if (!visit(0.0)) continue;
    double t = start;
    bool ok = true;
    for (; t <= stop; t += step) {
      if (t == 0.0 && start == 0.0) continue;
      if (!(ok = visit(t))) break;
    }
    if (ok && t - stop < step - 1e-6) visit(stop);
  }
  return 0;
}

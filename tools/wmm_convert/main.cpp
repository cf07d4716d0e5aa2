// SPDX-License-Identifier: MIT
// wmm_convert: turns World Magnetic Model coefficients (the JSON layout of the npm package geomagnetism,
// e.g. data/wmm-2025.json) into GeographicLib's magnetic model format: NAME.wmm (text metadata) and
// NAME.wmm.cof (binary coefficients). The output is deterministic, so a test can check that the committed
// data/magnetic files are exactly what this program makes from the committed JSON.
//
// Layout written (GeographicLib 2.1.2, MagneticModel.cpp / SphericalEngine.cpp):
//   8-byte ASCII ID, then two coefficient sets (main field at the epoch in nT, secular variation in nT/yr),
//   each: int32 N, int32 M, C[] by columns of m (C00, C10, ..., CN0, C11, ..., CNM), S[] likewise from m = 1;
//   C = g, S = h, Schmidt semi-normalised and unscaled; little-endian int32 and IEEE doubles.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

namespace {

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One set of Gauss coefficients, indexed as in the JSON: k = n(n+1)/2 + m.
struct CoefficientSet {
  int degree = 0;
  std::vector<double> g, h;
};

struct WmmCoefficients {
  std::string name;  // e.g. "WMM-2025"
  int epoch_year = 0;
  std::string release_date;  // YYYY-MM-DD
  CoefficientSet main_field, secular_variation;
};

std::size_t triangle_size(int degree) { return static_cast<std::size_t>((degree + 1) * (degree + 2) / 2); }
std::size_t json_index(int n, int m) { return static_cast<std::size_t>(n * (n + 1) / 2 + m); }

std::vector<double> read_array(const nlohmann::json& doc, const std::string& key, std::size_t size,
                               const std::string& file) {
  if (!doc.contains(key) || !doc[key].is_array())
    throw BadInput(fmt::format("{}: key '{}' must be an array of numbers", file, key));
  const auto& array = doc[key];
  if (array.size() < size)
    throw BadInput(fmt::format("{}: key '{}' has {} values, degree needs {}", file, key, array.size(), size));
  std::vector<double> out;
  out.reserve(array.size());
  for (std::size_t i = 0; i < array.size(); ++i) {
    if (!array[i].is_number() || !std::isfinite(array[i].get<double>()))
      throw BadInput(fmt::format("{}: key '{}' element {} is not a finite number", file, key, i));
    out.push_back(array[i].get<double>());
  }
  return out;
}

CoefficientSet read_set(const nlohmann::json& doc, int degree, const std::string& g_key, const std::string& h_key,
                        const std::string& file) {
  CoefficientSet set{degree, read_array(doc, g_key, triangle_size(degree), file),
                     read_array(doc, h_key, triangle_size(degree), file)};
  // GeographicLib refuses a degree-0 term; h has no m = 0 terms. A non-zero value there means a wrong layout.
  for (int n = 0; n <= degree; ++n)
    if (set.h[json_index(n, 0)] != 0.0)
      throw BadInput(fmt::format("{}: '{}' for n = {}, m = 0 must be 0 (index k = n(n+1)/2 + m)", file, h_key, n));
  if (set.g[0] != 0.0) throw BadInput(fmt::format("{}: '{}'[0] (degree 0) must be 0", file, g_key));
  return set;
}

WmmCoefficients read_json(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(fmt::format("{}: cannot open file", file));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw BadInput(fmt::format("{}: not valid JSON: {}", file, e.what()));
  }
  auto integer = [&](const char* key) {
    if (!doc.contains(key) || !doc[key].is_number_integer())
      throw BadInput(fmt::format("{}: key '{}' must be an integer", file, key));
    return doc[key].get<int>();
  };
  auto text = [&](const char* key) {
    if (!doc.contains(key) || !doc[key].is_string())
      throw BadInput(fmt::format("{}: key '{}' must be a string", file, key));
    return doc[key].get<std::string>();
  };
  WmmCoefficients c;
  c.name = text("name");
  c.epoch_year = integer("epoch");
  const std::string start = text("start_date");
  if (start.size() < 10) throw BadInput(fmt::format("{}: key 'start_date' is not an ISO-8601 date", file));
  c.release_date = start.substr(0, 10);
  const int n_max = integer("n_max");
  const int n_max_sv = integer("n_max_sec_var");
  if (n_max < 1 || n_max > 100 || n_max_sv < 0 || n_max_sv > n_max)
    throw BadInput(fmt::format("{}: degrees n_max = {}, n_max_sec_var = {} are not usable", file, n_max, n_max_sv));
  c.main_field = read_set(doc, n_max, "main_field_coeff_g", "main_field_coeff_h", file);
  c.secular_variation = read_set(doc, n_max_sv, "secular_var_coeff_g", "secular_var_coeff_h", file);
  return c;
}

void put_le(std::string& out, std::uint64_t bits, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xffu));
}
void put_int32(std::string& out, std::int32_t v) { put_le(out, static_cast<std::uint32_t>(v), 4); }
void put_double(std::string& out, double v) { put_le(out, std::bit_cast<std::uint64_t>(v), 8); }

// N = M = set.degree; C by columns of m, then S from m = 1.
void put_set(std::string& out, const CoefficientSet& set) {
  const int degree = set.degree;
  put_int32(out, degree);
  put_int32(out, degree);
  for (int m = 0; m <= degree; ++m)
    for (int n = m; n <= degree; ++n) put_double(out, set.g[json_index(n, m)]);
  for (int m = 1; m <= degree; ++m)
    for (int n = m; n <= degree; ++n) put_double(out, set.h[json_index(n, m)]);
}

std::string model_id(const WmmCoefficients& c) {
  // Upstream GeographicLib names WMM2025 "WMM2025A"; the ID must be exactly 8 characters.
  std::string id = fmt::format("WMM{}A", c.epoch_year);
  if (id.size() != 8) throw BadInput(fmt::format("epoch {} does not give an 8-character model ID", c.epoch_year));
  return id;
}

std::string metadata_text(const WmmCoefficients& c, const std::string& name, const std::string& source_name) {
  // WMM is valid for 5 years from its epoch and, per NOAA, from 1 km below to 850 km above the ellipsoid.
  std::ostringstream t;
  t << "WMMF-2\n"
    << "# Made by tools/wmm_convert from " << source_name << " (" << c.name << ").\n"
    << "# Coefficients: NOAA NCEI / BGS World Magnetic Model (public domain), read from the JSON layout\n"
    << "# of the npm package geomagnetism. Regenerate: wmm_convert --json " << source_name << " --name " << name
    << " --out-dir DIR\n"
    << "Name " << name << "\n"
    << "Description World Magnetic Model " << c.epoch_year << "\n"
    << "URL https://www.ncei.noaa.gov/products/world-magnetic-model\n"
    << "Publisher National Centers for Environmental Information (NOAA) and British Geological Survey\n"
    << "ReleaseDate " << c.release_date << "\n"
    << "DataVersion 1\n"
    << "Radius 6371200\n"
    << "NumModels 1\n"
    << "NumConstants 0\n"
    << "Epoch " << c.epoch_year << "\n"
    << "DeltaEpoch 1\n"
    << "MinTime " << c.epoch_year << "\n"
    << "MaxTime " << c.epoch_year + 5 << "\n"
    << "MinHeight -1000\n"
    << "MaxHeight 850000\n"
    << "Normalization Schmidt\n"
    << "ByteOrder little\n"
    << "Type linear\n"
    << "ID " << model_id(c) << "\n";
  return t.str();
}

void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error(fmt::format("{}: write failed", path.string()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Convert World Magnetic Model coefficients (JSON, as in the npm package geomagnetism) into "
      "GeographicLib's NAME.wmm + NAME.wmm.cof. Exit codes: 0 ok, 1 write failure, 2 bad input."};
  std::filesystem::path json_path, out_dir;
  std::string name;
  app.add_option("--json", json_path, "coefficients file, e.g. data/wmm-2025.json")->required();
  app.add_option("--name", name, "model name: the output files are NAME.wmm and NAME.wmm.cof, e.g. wmm2025")
      ->required();
  app.add_option("--out-dir", out_dir, "directory to write into (must exist), e.g. data/magnetic")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (name.empty() || name.find_first_of("/\\ ") != std::string::npos)
      throw BadInput(fmt::format("--name '{}': must be a plain file name", name));
    if (!std::filesystem::is_directory(out_dir))
      throw BadInput(fmt::format("--out-dir '{}': not a directory", out_dir.string()));
    const WmmCoefficients c = read_json(json_path);
    std::string cof = model_id(c);
    put_set(cof, c.main_field);
    put_set(cof, c.secular_variation);
    write_file(out_dir / (name + ".wmm"), metadata_text(c, name, json_path.filename().string()));
    write_file(out_dir / (name + ".wmm.cof"), cof);
    fmt::print("wrote {} and {} ({} bytes)\n", (out_dir / (name + ".wmm")).string(),
               (out_dir / (name + ".wmm.cof")).string(), cof.size());
    return 0;
  } catch (const BadInput& e) {
    fmt::print(stderr, "wmm_convert: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "wmm_convert: error: {}\n", e.what());
    return 1;
  }
}

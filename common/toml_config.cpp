// SPDX-License-Identifier: MIT
#include "common/toml_config.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/echo.hpp"
#include "common/errors.hpp"
#include "common/file_text.hpp"

namespace hh {
namespace {

std::string_view type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "floating-point";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::array:
      return "array";
    case toml::node_type::table:
      return "table";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    default:
      return "none";
  }
}

std::optional<double> as_number(const toml::node& node) {
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = node.as_floating_point()) return f->get();
  return std::nullopt;
}

}  // namespace

TomlDocument TomlDocument::load(const std::filesystem::path& file) {
  return parse(read_text_file(file), file.string());
}

TomlDocument TomlDocument::parse(std::string_view text, std::string file_name) {
  auto file = std::make_shared<const std::string>(std::move(file_name));
  auto owned_text = std::make_shared<const std::string>(text);
  try {
    auto table = std::make_shared<const toml::table>(toml::parse(*owned_text, *file));
    return TomlDocument(std::move(table), std::move(file), std::move(owned_text));
  } catch (const toml::parse_error& e) {
    throw InputError(
        fmt::format("{}:{}:{}: {}", *file, e.source().begin.line, e.source().begin.column, e.description()));
  }
}

TomlSection TomlDocument::root() const { return TomlSection(table_.get(), file_, "", table_); }

TomlSection::TomlSection(const toml::table* table, std::shared_ptr<const std::string> file, std::string path,
                         std::shared_ptr<const void> owner)
    : table_(table),
      file_(std::move(file)),
      path_(std::move(path)),
      owner_(std::move(owner)),
      read_(std::make_shared<std::set<std::string, std::less<>>>()) {}

bool TomlSection::has(std::string_view key) const { return table_->get(key) != nullptr; }

std::string_view TomlSection::type_of(std::string_view key) const {
  const toml::node* node = table_->get(key);
  return node ? type_name(*node) : std::string_view{};
}

const toml::node* TomlSection::find(std::string_view key) const {
  const toml::node* node = table_->get(key);
  if (node) read_->emplace(key);
  return node;
}

const toml::node& TomlSection::require(std::string_view key) const {
  const toml::node* node = find(key);
  if (!node) fail(key, "is required but missing");
  return *node;
}

std::string TomlSection::where_node(const toml::node& node) const {
  const auto& src = node.source();
  if (src.begin.line == 0) return *file_;
  return fmt::format("{}:{}", *file_, src.begin.line);
}

std::string TomlSection::where(std::string_view key) const {
  if (const toml::node* node = table_->get(key)) return where_node(*node);
  return where_node(*table_);
}

std::string TomlSection::dotted(std::string_view key) const {
  return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
}

void TomlSection::fail(std::string_view key, std::string_view message) const {
  throw InputError(fmt::format("{}: key '{}': {}", where(key), dotted(key), message));
}

namespace {
std::uint32_t line_of(const toml::key& key, const toml::node& node) {
  return key.source().begin.line ? key.source().begin.line : node.source().begin.line;
}
}  // namespace

void TomlSection::reject_unknown() const {
  // The table is ordered by key, not by position: report the unknown key that comes first in the file.
  const toml::key* first = nullptr;
  std::uint32_t first_line = 0;
  for (auto&& [key, node] : *table_) {
    if (read_->contains(key.str())) continue;
    const std::uint32_t line = line_of(key, node);
    if (!first || line < first_line) {
      first = &key;
      first_line = line;
    }
  }
  if (first) throw InputError(fmt::format("{}:{}: unknown key '{}'", *file_, first_line, dotted(first->str())));
}

double TomlSection::number(std::string_view key) const {
  const toml::node& node = require(key);
  const auto value = as_number(node);
  if (!value) fail(key, fmt::format("must be a number, not a {}", type_name(node)));
  if (!std::isfinite(*value)) fail(key, "must be finite");
  return *value;
}

double TomlSection::number_or(std::string_view key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

std::optional<double> TomlSection::optional_number(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return number(key);
}

double TomlSection::positive_number(std::string_view key) const {
  const double value = number(key);
  if (!(value > 0)) fail(key, fmt::format("must be > 0, got {}", value));
  return value;
}

double TomlSection::number_in(std::string_view key, double lo, double hi) const {
  const double value = number(key);
  if (value < lo || value > hi) fail(key, fmt::format("must be in [{}, {}], got {}", lo, hi, value));
  return value;
}

std::int64_t TomlSection::integer(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* value = node.as_integer();
  if (!value) fail(key, fmt::format("must be an integer, not a {}", type_name(node)));
  return value->get();
}

std::int64_t TomlSection::integer_or(std::string_view key, std::int64_t fallback) const {
  return has(key) ? integer(key) : fallback;
}

std::int64_t TomlSection::integer_in(std::string_view key, std::int64_t lo, std::int64_t hi) const {
  const std::int64_t value = integer(key);
  if (value < lo || value > hi) fail(key, fmt::format("must be in [{}, {}], got {}", lo, hi, value));
  return value;
}

std::string TomlSection::string(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* value = node.as_string();
  if (!value) fail(key, fmt::format("must be a string, not a {}", type_name(node)));
  return value->get();
}

std::string TomlSection::string_or(std::string_view key, std::string_view fallback) const {
  return has(key) ? string(key) : std::string(fallback);
}

std::optional<std::string> TomlSection::optional_string(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return string(key);
}

std::string TomlSection::choice(std::string_view key, const std::vector<std::string>& choices) const {
  std::string value = string(key);
  for (const auto& c : choices)
    if (c == value) return value;
  fail(key, fmt::format("{} is not one of: {}", echo(value), fmt::join(choices, ", ")));
}

bool TomlSection::boolean(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* value = node.as_boolean();
  if (!value) fail(key, fmt::format("must be true or false, not a {}", type_name(node)));
  return value->get();
}

bool TomlSection::boolean_or(std::string_view key, bool fallback) const { return has(key) ? boolean(key) : fallback; }

std::vector<double> TomlSection::numbers(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* array = node.as_array();
  if (!array) fail(key, fmt::format("must be an array of numbers, not a {}", type_name(node)));
  std::vector<double> out;
  out.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto value = as_number(*array->get(i));
    if (!value) fail(key, fmt::format("element {} must be a number, not a {}", i + 1, type_name(*array->get(i))));
    if (!std::isfinite(*value)) fail(key, fmt::format("element {} must be finite", i + 1));
    out.push_back(*value);
  }
  return out;
}

std::array<double, 3> TomlSection::vec3(std::string_view key) const {
  const auto values = numbers(key);
  if (values.size() != 3) fail(key, fmt::format("must have 3 numbers [x, y, z], got {}", values.size()));
  return {values[0], values[1], values[2]};
}

std::vector<std::array<double, 3>> TomlSection::vec3_list(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* array = node.as_array();
  if (!array) fail(key, fmt::format("must be an array of [x, y, z] arrays, not a {}", type_name(node)));
  std::vector<std::array<double, 3>> out;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto* row = array->get(i)->as_array();
    if (!row || row->size() != 3) fail(key, fmt::format("element {} must be an array of 3 numbers [x, y, z]", i + 1));
    std::array<double, 3> v{};
    for (std::size_t j = 0; j < 3; ++j) {
      const auto value = as_number(*row->get(j));
      if (!value || !std::isfinite(*value)) fail(key, fmt::format("element {} must hold 3 finite numbers", i + 1));
      v[j] = *value;
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> TomlSection::strings(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* array = node.as_array();
  if (!array) fail(key, fmt::format("must be an array of strings, not a {}", type_name(node)));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto* value = array->get(i)->as_string();
    if (!value) fail(key, fmt::format("element {} must be a string", i + 1));
    out.push_back(value->get());
  }
  return out;
}

TomlSection TomlSection::section(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* table = node.as_table();
  if (!table) fail(key, fmt::format("must be a table, not a {}", type_name(node)));
  return TomlSection(table, file_, dotted(key), owner_);
}

std::optional<TomlSection> TomlSection::optional_section(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return section(key);
}

std::vector<TomlSection> TomlSection::sections(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* array = node.as_array();
  if (!array) fail(key, fmt::format("must be an array of tables ([[{}]]), not a {}", dotted(key), type_name(node)));
  std::vector<TomlSection> out;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto* table = array->get(i)->as_table();
    if (!table) fail(key, fmt::format("element {} must be a table", i + 1));
    out.emplace_back(table, file_, fmt::format("{}[{}]", dotted(key), i), owner_);
  }
  return out;
}

std::vector<std::string> TomlSection::keys() const {
  std::vector<std::pair<std::uint32_t, std::string>> lines;
  for (auto&& [key, node] : *table_) lines.emplace_back(line_of(key, node), key.str());
  std::stable_sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (auto& [line, key] : lines) out.push_back(std::move(key));
  return out;
}

}  // namespace hh

// SPDX-License-Identifier: MIT
#pragma once
// Strict reading of TOML configuration (cage, scenario, simulation files). Every accessor names the file, line
// and dotted key when a value is missing, of the wrong type or out of range, and reject_unknown() refuses keys
// nobody read, so a typo never silently falls back to a default. All failures throw hh::InputError.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace hh {

class TomlSection;

class TomlDocument {
 public:
  // Parses a file; a syntax error becomes "FILE:LINE:COL: message".
  static TomlDocument load(const std::filesystem::path& file);
  // Parses text; `file_name` is used in messages.
  static TomlDocument parse(std::string_view text, std::string file_name);

  [[nodiscard]] TomlSection root() const;
  [[nodiscard]] const std::string& file_name() const { return *file_; }
  [[nodiscard]] const std::string& text() const { return *text_; }

 private:
  TomlDocument(std::shared_ptr<const toml::table> table, std::shared_ptr<const std::string> file,
               std::shared_ptr<const std::string> text)
      : table_(std::move(table)), file_(std::move(file)), text_(std::move(text)) {}
  std::shared_ptr<const toml::table> table_;
  std::shared_ptr<const std::string> file_;
  std::shared_ptr<const std::string> text_;
};

// A view of one table. Copies share the record of which keys were read.
class TomlSection {
 public:
  TomlSection(const toml::table* table, std::shared_ptr<const std::string> file, std::string path,
              std::shared_ptr<const void> owner);

  [[nodiscard]] bool has(std::string_view key) const;
  // "string", "integer", "floating-point", "boolean", "array", "table", ... or "" when absent.
  [[nodiscard]] std::string_view type_of(std::string_view key) const;

  [[nodiscard]] double number(std::string_view key) const;  // integer or float
  [[nodiscard]] double number_or(std::string_view key, double fallback) const;
  [[nodiscard]] std::optional<double> optional_number(std::string_view key) const;
  [[nodiscard]] double positive_number(std::string_view key) const;  // > 0 and finite
  [[nodiscard]] double number_in(std::string_view key, double lo, double hi) const;

  [[nodiscard]] std::int64_t integer(std::string_view key) const;
  [[nodiscard]] std::int64_t integer_or(std::string_view key, std::int64_t fallback) const;
  [[nodiscard]] std::int64_t integer_in(std::string_view key, std::int64_t lo, std::int64_t hi) const;

  [[nodiscard]] std::string string(std::string_view key) const;
  [[nodiscard]] std::string string_or(std::string_view key, std::string_view fallback) const;
  [[nodiscard]] std::optional<std::string> optional_string(std::string_view key) const;
  // One of `choices`; the message lists them.
  [[nodiscard]] std::string choice(std::string_view key, const std::vector<std::string>& choices) const;
  // One of `words` (a vocabulary's enumerators, vocabulary/), by its to_string text; the message lists them.
  template <typename Word, std::size_t N>
  [[nodiscard]] Word word(std::string_view key, const Word (&words)[N]) const {
    std::vector<std::string> texts;
    for (const Word w : words) texts.emplace_back(to_string(w));
    const std::string text = choice(key, texts);
    for (std::size_t i = 0; i < N; ++i)
      if (texts[i] == text) return words[i];
    return words[0];  // unreachable: choice() refused any other text
  }

  [[nodiscard]] bool boolean(std::string_view key) const;
  [[nodiscard]] bool boolean_or(std::string_view key, bool fallback) const;

  [[nodiscard]] std::vector<double> numbers(std::string_view key) const;  // array of numbers
  [[nodiscard]] std::array<double, 3> vec3(std::string_view key) const;   // array of exactly 3 numbers
  [[nodiscard]] std::vector<std::array<double, 3>> vec3_list(std::string_view key) const;
  [[nodiscard]] std::vector<std::string> strings(std::string_view key) const;

  [[nodiscard]] TomlSection section(std::string_view key) const;
  [[nodiscard]] std::optional<TomlSection> optional_section(std::string_view key) const;
  [[nodiscard]] std::vector<TomlSection> sections(std::string_view key) const;  // array of tables
  [[nodiscard]] std::vector<std::string> keys() const;                          // in file order

  // "FILE:LINE" of the key (of this table when the key is absent).
  [[nodiscard]] std::string where(std::string_view key) const;
  // Dotted path of a key in this table, e.g. "axes.x.max_current_A".
  [[nodiscard]] std::string dotted(std::string_view key) const;
  // Throws InputError "FILE:LINE: key 'a.b': message".
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;
  // Throws for the first key in this table that no accessor has read.
  void reject_unknown() const;

  [[nodiscard]] const std::string& file_name() const { return *file_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  const toml::node* find(std::string_view key) const;     // marks the key read
  const toml::node& require(std::string_view key) const;  // marks read; fails when absent
  std::string where_node(const toml::node& node) const;

  const toml::table* table_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::shared_ptr<const void> owner_;  // keeps the parsed document alive
  std::shared_ptr<std::set<std::string, std::less<>>> read_;
};

}  // namespace hh

// SPDX-License-Identifier: MIT
#pragma once
// A thin RAII layer over the SQLite C API: a connection, prepared statements, transactions. Every error
// carries SQLite's message and the statement.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

#include "common/errors.hpp"

namespace hh::store {

// run.sqlite is not an SQLite database, or its pages are damaged (SQLITE_NOTADB, SQLITE_CORRUPT): bad input
// (exit 2), with SQLite's own message.
struct StoreDamaged : InputError {
  using InputError::InputError;
};

// The store cannot be written: disk full, a file-size limit, an I/O error (SQLITE_FULL, SQLITE_IOERR). A run
// that meets it is marked failed, as far as the store still takes writes.
struct StoreWriteFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, double value);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, std::string_view value);
  Statement& bind_null(int index);
  template <typename T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind_null(index);
  }
  // Runs to completion (statements without results).
  void run();
  // Steps once; true while a row is available.
  bool step();
  void reset();

  [[nodiscard]] double column_double(int index) const;
  [[nodiscard]] std::int64_t column_int(int index) const;
  [[nodiscard]] std::string column_text(int index) const;
  [[nodiscard]] bool column_is_null(int index) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
};

class Database {
 public:
  enum class Mode { read_write, create, read_only };
  // Opens (or creates) a database file. read_only never writes it: a run archived read-only, or another user's.
  Database(const std::string& path, Mode mode);
  ~Database();
  Database(Database&& other) noexcept;
  Database& operator=(Database&&) = delete;
  Database(const Database&) = delete;

  void exec(std::string_view sql);
  [[nodiscard]] sqlite3* handle() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

// BEGIN IMMEDIATE on construction; ROLLBACK unless commit() was called.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace hh::store

#pragma once
// A thin RAII layer over libsqlite3 for the rosbag2 reader and writer and the tile store: one
// connection, prepared statements, and every failure an InputError naming the file (SqliteError
// keeps SQLite's code, so a reader can tell a damaged page from a misuse).
#include <sqlite3.h>

#include <cstdint>
#include <string>

#include "core/error.hpp"

namespace thermomap::drivers {

class SqliteError : public InputError {
 public:
  SqliteError(const std::string& what, int code) : InputError(what), code_(code) {}
  int code() const { return code_; }
  // The data is damaged or cut (corrupt page, short read), not misused.
  bool damaged() const;

 private:
  int code_;
};

// "file:/abs/path?QUERY" with the path percent-encoded, for sqlite3_open_v2's URI mode.
std::string sqliteUri(const std::string& path, const std::string& query);

class SqliteDatabase {
 public:
  // `name` is what errors call the file; `uri` what SQLite opens; flags SQLITE_OPEN_*.
  SqliteDatabase(std::string name, const std::string& uri, int flags);
  ~SqliteDatabase();
  SqliteDatabase(const SqliteDatabase&) = delete;
  SqliteDatabase& operator=(const SqliteDatabase&) = delete;

  sqlite3* handle() const { return db_; }
  const std::string& name() const { return name_; }
  void exec(const std::string& sql);
  bool hasTable(const std::string& table);
  bool hasColumn(const std::string& table, const std::string& column);
  [[noreturn]] void fail(const std::string& what, int code) const;

 private:
  std::string name_;
  sqlite3* db_ = nullptr;
};

class SqliteStatement {
 public:
  SqliteStatement(SqliteDatabase& db, const std::string& sql);
  ~SqliteStatement();
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;

  // true: a row is ready; false: done. Throws SqliteError naming the file and the statement.
  bool step();
  void reset();
  void bind(int index, std::int64_t value);
  void bind(int index, const std::string& text);
  void bindBlob(int index, const std::uint8_t* data, std::size_t size);

  std::int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  std::string text(int column) const;
  // The column's bytes (never nullptr, also when empty); valid until the next step or reset.
  const std::uint8_t* blob(int column, std::size_t& size) const;

 private:
  SqliteDatabase& db_;
  std::string sql_;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace thermomap::drivers

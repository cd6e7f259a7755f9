#include "drivers/sqlite_database.hpp"

#include <cctype>
#include <filesystem>

namespace thermomap::drivers {

bool SqliteError::damaged() const {
  const int primary = code_ & 0xff;
  return primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB || primary == SQLITE_IOERR || primary == SQLITE_FORMAT;
}

std::string sqliteUri(const std::string& path, const std::string& query) {
  static const char* hex = "0123456789ABCDEF";
  std::string out = "file:";
  for (unsigned char c : std::filesystem::absolute(path).string()) {
    const bool plain = std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~';
    if (plain) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return query.empty() ? out : out + "?" + query;
}

SqliteDatabase::SqliteDatabase(std::string name, const std::string& uri, int flags) : name_(std::move(name)) {
  const int rc = sqlite3_open_v2(uri.c_str(), &db_, flags | SQLITE_OPEN_URI, nullptr);
  if (rc != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw SqliteError(name_ + ": cannot open as SQLite3: " + why, rc);
  }
  sqlite3_extended_result_codes(db_, 1);
}

SqliteDatabase::~SqliteDatabase() { sqlite3_close_v2(db_); }

void SqliteDatabase::fail(const std::string& what, int code) const {
  throw SqliteError(name_ + ": " + what + ": " + sqlite3_errmsg(db_), code);
}

void SqliteDatabase::exec(const std::string& sql) {
  char* error = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    const std::string why = error ? error : sqlite3_errstr(rc);
    sqlite3_free(error);
    throw SqliteError(name_ + ": " + sql + ": " + why, rc);
  }
}

bool SqliteDatabase::hasTable(const std::string& table) {
  SqliteStatement s(*this, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  s.bind(1, table);
  return s.step();
}

bool SqliteDatabase::hasColumn(const std::string& table, const std::string& column) {
  SqliteStatement s(*this, "SELECT 1 FROM pragma_table_info(?) WHERE name = ?");
  s.bind(1, table);
  s.bind(2, column);
  return s.step();
}

SqliteStatement::SqliteStatement(SqliteDatabase& db, const std::string& sql) : db_(db), sql_(sql) {
  const int rc = sqlite3_prepare_v2(db.handle(), sql.c_str(), -1, &stmt_, nullptr);
  if (rc != SQLITE_OK) db_.fail(sql_, rc);
}

SqliteStatement::~SqliteStatement() { sqlite3_finalize(stmt_); }

bool SqliteStatement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_.fail(sql_, rc);
}

void SqliteStatement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

void SqliteStatement::bind(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK) db_.fail(sql_, rc);
}

void SqliteStatement::bind(int index, const std::string& text) {
  const int rc = sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) db_.fail(sql_, rc);
}

void SqliteStatement::bindBlob(int index, const std::uint8_t* data, std::size_t size) {
  // SQLITE_STATIC: the caller's bytes stay put until the statement has been stepped.
  const int rc = sqlite3_bind_blob64(stmt_, index, size ? data : reinterpret_cast<const std::uint8_t*>(""), size, SQLITE_STATIC);
  if (rc != SQLITE_OK) db_.fail(sql_, rc);
}

std::string SqliteStatement::text(int column) const {
  const unsigned char* t = sqlite3_column_text(stmt_, column);
  return t ? std::string(reinterpret_cast<const char*>(t), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)))
           : std::string();
}

const std::uint8_t* SqliteStatement::blob(int column, std::size_t& size) const {
  const void* p = sqlite3_column_blob(stmt_, column);
  size = static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column));
  static const std::uint8_t kEmpty = 0;  // an empty blob still has an address
  return p ? static_cast<const std::uint8_t*>(p) : &kEmpty;
}

}  // namespace thermomap::drivers

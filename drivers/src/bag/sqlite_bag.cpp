#include "bag/sqlite_bag.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "drivers/compression.hpp"
#include "bag/sqlite_file_state.hpp"
#include "bag/sqlite_whole_pages_vfs.hpp"

namespace thermomap::drivers::bag {
namespace {

constexpr std::uint8_t kZstdMagic[4] = {0x28, 0xB5, 0x2F, 0xFD};

// A zstd frame may expand far (a black image compresses a thousandfold), never past this.
std::uint64_t decompressionLimit(std::uint64_t compressed) { return (std::uint64_t{64} << 20) + 1024 * compressed; }

bool startsWithZstd(const std::uint8_t* data, std::size_t size) {
  return size >= 4 && std::memcmp(data, kZstdMagic, 4) == 0;
}

bool fileStartsWithZstd(const std::string& path) {
  std::uint8_t head[4] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head), 4);
  return in.gcount() == 4 && startsWithZstd(head, 4);
}

MessageEncoding encodingOf(const std::string& path, const std::string& topic, const std::string& format) {
  if (format == "cdr") return MessageEncoding::cdr;
  if (format == "ros1") return MessageEncoding::ros1;
  throw InputError(path + ": topic " + topic + ": serialization_format '" + format + "' is neither cdr nor ros1");
}

}  // namespace

SqliteBag::SqliteBag(const std::string& path, const std::string& compression) : path_(path) {
  if (compression == "zstd") {
    zstdRows_ = true;
  } else if (!compression.empty()) {
    throw InputError(path + ": per-message compression '" + compression + "' is not supported (zstd or none)");
  }
  if (fileStartsWithZstd(path)) {
    openDecompressed();
  } else {
    const SqliteFileState state = inspectSqliteFile(path);
    salvage_ = state.salvage(path);
    if (state.needsPrivateCopy()) {
      openCopy();
    } else if (state.cut()) {
      // Nothing beside it to read (no journal, no WAL frames): immutable, shown up to its last whole page.
      open(path, "mode=ro&immutable=1&vfs=" + std::string(wholePagesVfs()) + "&whole_bytes=" +
                     std::to_string(state.wholePages() * state.pageSize), SQLITE_OPEN_READONLY);
    } else {
      // immutable=1 only for a WAL-mode file with no WAL to read: mode=ro would create one.
      open(path, state.needsImmutable() ? "mode=ro&immutable=1" : "mode=ro", SQLITE_OPEN_READONLY);
    }
  }
  // A cut file declares more pages than it has; SQLite reads it only with the schema unlocked
  // (a connection setting: nothing is written).
  if (salvage_.salvaged) db_->exec("PRAGMA writable_schema = ON");
  readChannels();
  checkIndex();
  if (salvage_.salvaged) {
    rows_ = scanRows(true);
    salvage_.recoveredMessages = rows_->size();
  }
}

void SqliteBag::open(const std::string& file, const std::string& query, int flags) {
  db_ = std::make_unique<SqliteDatabase>(path_, sqliteUri(file, query), flags);
}

// rosbag2's compression_mode file: the whole .db3 is one zstd stream; it is read from a
// decompressed private copy. A stream that ends early leaves a cut database, salvaged as such.
void SqliteBag::openDecompressed() {
  temp_ = std::make_unique<TempFolder>();
  const std::string copy = temp_->path() + "/decompressed.db3";
  std::error_code ec;
  const std::uint64_t compressed = std::filesystem::file_size(path_, ec);
  const bool whole = zstdDecompressFile(path_, copy, decompressionLimit(compressed));
  SqliteFileState state;
  try {
    state = inspectSqliteFile(copy);
  } catch (const InputError&) {
    throw InputError(path_ + ": does not decompress to a SQLite3 file" + (whole ? "" : " (its zstd data ends early)"));
  }
  salvage_ = state.salvage(path_);
  if (!whole && !salvage_.salvaged) {
    salvage_.salvaged = true;
    salvage_.dataEnd = state.fileSize;
  }
  open(copy, "mode=ro&immutable=1&vfs=" + std::string(wholePagesVfs()) + "&whole_bytes=" +
                 std::to_string(state.wholePages() * state.pageSize), SQLITE_OPEN_READONLY);
}

// A hot journal or a WAL with frames: SQLite rolls back or replays them on a copy it may write.
void SqliteBag::openCopy() {
  temp_ = std::make_unique<TempFolder>();
  const std::string copy = copyWithSidecars(path_, *temp_);
  try {
    open(copy, "", SQLITE_OPEN_READWRITE);
    db_->exec("SELECT count(*) FROM sqlite_master");
  } catch (const SqliteError& e) {
    if (!e.damaged()) throw;
    // The rollback itself failed (a journal over a cut file): read the file as it stands.
    open(copy, "mode=ro&immutable=1", SQLITE_OPEN_READONLY);
  }
}

void SqliteBag::readChannels() {
  for (const char* table : {"topics", "messages"})
    if (!db_->hasTable(table)) throw InputError(path_ + ": no " + table + " table: not a rosbag2 SQLite3 file");
  SqliteStatement s(*db_, "SELECT id, name, type, serialization_format FROM topics ORDER BY id");
  while (s.step()) {
    Channel c{s.text(1), s.text(2), encodingOf(path_, s.text(1), s.text(3)), {}};
    channels_.emplace(s.integer(0), std::move(c));
  }
  readDefinitions();
}

// rosbag2 (iron on) stores each type's definition once; older files have no such table. The
// definitions only matter for copying the bag, so a table that damage made unreadable leaves
// them empty rather than failing the open.
void SqliteBag::readDefinitions() {
  std::map<std::string, StoredDefinition> byType;
  try {
    if (!db_->hasTable("message_definitions")) return;
    SqliteStatement s(*db_, "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions");
    while (s.step()) byType.try_emplace(s.text(0), StoredDefinition{s.text(1), s.text(2), ""});
  } catch (const SqliteError& e) {
    if (!e.damaged()) throw;
  }
  for (auto& [id, c] : channels_)
    if (const auto it = byType.find(c.type); it != byType.end()) c.definition = it->second;
}

void SqliteBag::checkIndex() {
  SqliteStatement plan(*db_, "EXPLAIN QUERY PLAN SELECT id, topic_id, timestamp, data FROM messages ORDER BY timestamp, id");
  indexed_ = true;
  while (plan.step())
    if (plan.text(3).find("TEMP B-TREE") != std::string::npos) indexed_ = false;
}

const std::vector<SqliteBag::Row>& SqliteBag::rows() {
  if (!rows_) rows_ = scanRows(false);
  return *rows_;
}

// Table order reaches every leaf page SQLite can still find; the first damaged one ends it.
// With readData every row's bytes (overflow pages included) are checked on the way.
std::vector<SqliteBag::Row> SqliteBag::scanRows(bool readData) {
  std::vector<Row> rows;
  try {
    SqliteStatement s(*db_, readData ? "SELECT id, topic_id, timestamp, data FROM messages ORDER BY id"
                                     : "SELECT id, topic_id, timestamp FROM messages ORDER BY id");
    while (s.step()) rows.push_back({s.integer(2), s.integer(0), s.integer(1)});
  } catch (const SqliteError& e) {
    if (!e.damaged()) throw;
    noteDamage(rows.size());
  }
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.time != b.time ? a.time < b.time : a.id < b.id; });
  return rows;
}

void SqliteBag::noteDamage(std::uint64_t delivered) {
  if (!salvage_.salvaged) {
    // Damage inside a file whose size and sidecars looked whole: SQLite does not say at which
    // page, so the data is taken to end with the file.
    std::error_code ec;
    salvage_.salvaged = true;
    salvage_.file = path_;
    salvage_.dataEnd = std::filesystem::file_size(path_, ec);
    salvage_.lostBytes = 0;
  }
  salvage_.recoveredMessages = delivered;
}

void SqliteBag::payload(std::int64_t id, const Channel& channel, const std::uint8_t*& data, std::size_t& size) {
  const bool compressed = zstdRows_ || (channel.encoding == MessageEncoding::cdr && startsWithZstd(data, size));
  if (!compressed) return;
  const std::string what = path_ + ": messages row " + std::to_string(id) + " (" + channel.topic + ")";
  if (!startsWithZstd(data, size)) throw InputError(what + ": not a zstd frame, though the bag's messages are zstd-compressed");
  buffer_ = zstdDecompress(data, size, decompressionLimit(size), what);
  data = buffer_.data();
  size = buffer_.size();
}

}  // namespace thermomap::drivers::bag

#pragma once
// One rosbag2 SQLite3 file opened for reading (bag/sqlite_container.cpp builds the Container on
// it): the connection (in place, read-only; or on a private copy where a .db3.zstd was
// decompressed or an unfinished transaction must be rolled back), its topics as channels, how
// its rows are compressed, and, for a damaged file, the rows SQLite can still reach.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bag/container.hpp"
#include "drivers/sqlite_database.hpp"
#include "bag/sqlite_temp.hpp"

namespace thermomap::drivers::bag {

class SqliteBag {
 public:
  // `compression`: "zstd" (every row is a zstd frame) or "" (CDR rows that start with the zstd
  // magic are decompressed: a CDR row starts with its encapsulation header, 00 0x, never 28).
  SqliteBag(const std::string& path, const std::string& compression);

  // A message's key in log-time order.
  struct Row {
    Nanoseconds time;
    std::int64_t id;
    std::int64_t topic;
  };

  const std::string& path() const { return path_; }
  SqliteDatabase& db() { return *db_; }
  const std::map<std::int64_t, Channel>& channels() const { return channels_; }
  const BagSalvage& salvage() const { return salvage_; }
  // Whether "ORDER BY timestamp, id" walks an index rather than sorting every row.
  bool indexed() const { return indexed_; }
  // The rows SQLite reaches in rowid order before any damage, sorted by (time, id): read
  // at open for a damaged file, on first use for a file without a timestamp index.
  const std::vector<Row>& rows();
  bool scanned() const { return rows_.has_value(); }

  // A damaged page met while reading: the readable data ends there; `delivered` messages came
  // before it.
  void noteDamage(std::uint64_t delivered);
  // Row `id`'s stored bytes in, its message bytes out: decompressed (into a buffer valid until
  // the next call) where the rows are compressed. Throws InputError naming the file and row.
  void payload(std::int64_t id, const Channel& channel, const std::uint8_t*& data, std::size_t& size);

 private:
  void open(const std::string& file, const std::string& query, int flags);
  void openDecompressed();
  void openCopy();
  void readChannels();
  void readDefinitions();
  void checkIndex();
  std::vector<Row> scanRows(bool readData);

  std::string path_;
  bool zstdRows_ = false;
  std::unique_ptr<TempFolder> temp_;
  std::unique_ptr<SqliteDatabase> db_;
  std::map<std::int64_t, Channel> channels_;
  BagSalvage salvage_;
  bool indexed_ = false;
  std::optional<std::vector<Row>> rows_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace thermomap::drivers::bag

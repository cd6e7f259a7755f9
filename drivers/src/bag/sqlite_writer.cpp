// A rosbag2 bag directory as rosbag2 (Iron) writes it with its sqlite3 storage: NAME_0.db3 with
// the schema version 4 tables and metadata.yaml. Messages go in batched transactions on a WAL,
// so a recorder killed mid-recording leaves every committed batch readable; close() turns the
// file back into a plain single-file database (journal_mode DELETE) before metadata.yaml is
// written, last.
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "bag/message_writer.hpp"
#include "bag/rosbag2_metadata.hpp"
#include "drivers/sqlite_database.hpp"

namespace thermomap::drivers::bag {
namespace {

namespace fs = std::filesystem;

// rosbag2_storage_sqlite3's tables, character for character.
constexpr const char* kSchema =
    "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
    "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);"
    "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,serialization_format TEXT NOT NULL,"
    "offered_qos_profiles TEXT NOT NULL,type_description_hash TEXT NOT NULL);"
    "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,encoding TEXT NOT NULL,"
    "encoded_message_definition TEXT NOT NULL,type_description_hash TEXT NOT NULL);"
    "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
    "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
    "INSERT INTO schema VALUES(4, 'iron');";

// One transaction per this many messages or bytes, whichever comes first.
constexpr std::uint64_t kBatchMessages = 1000;
constexpr std::uint64_t kBatchBytes = 16 << 20;

struct Span {
  std::uint64_t count = 0;
  Nanoseconds first = std::numeric_limits<Nanoseconds>::max(), last = 0;
  void add(Nanoseconds t) {
    ++count;
    first = std::min(first, t);
    last = std::max(last, t);
  }
  Nanoseconds start() const { return count ? first : std::numeric_limits<Nanoseconds>::max(); }
  Nanoseconds duration() const { return count ? last - first : 0; }
};

std::string bagName(const std::string& directory) {
  fs::path p = fs::path(directory).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

std::unique_ptr<SqliteDatabase> createDatabase(const std::string& directory, const std::string& file) {
  std::error_code ec;
  if (fs::exists(directory, ec) && !fs::is_empty(directory, ec))
    throw InputError(directory + ": already exists and is not empty; a rosbag2 directory is written into a new one");
  fs::create_directories(directory, ec);
  if (ec) throw InputError(directory + ": cannot create the bag directory: " + ec.message());
  auto db = std::make_unique<SqliteDatabase>(file, sqliteUri(file, ""), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db->exec("PRAGMA journal_mode = WAL");
  db->exec("PRAGMA synchronous = NORMAL");
  db->exec(kSchema);
  return db;
}

class SqliteWriter : public ContainerWriter {
 public:
  explicit SqliteWriter(const std::string& directory)
      : directory_(directory),
        file_(bagName(directory) + "_0.db3"),
        db_(createDatabase(directory, (fs::path(directory) / file_).string())),
        insertTopic_(*db_, "INSERT INTO topics(id, name, type, serialization_format, offered_qos_profiles, "
                           "type_description_hash) VALUES(?, ?, ?, 'cdr', '', '')"),
        insertDefinition_(*db_, "INSERT INTO message_definitions(topic_type, encoding, encoded_message_definition, "
                                "type_description_hash) VALUES(?, 'ros2msg', ?, '')"),
        insertMessage_(*db_, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?, ?, ?)") {
    db_->exec("BEGIN");
  }

  ~SqliteWriter() override {
    // Not closed (an error on the way): keep what was written, without metadata.yaml.
    if (!closed_) try {
        db_->exec("COMMIT");
      } catch (const InputError&) {
      }
  }

  std::uint16_t addChannel(const std::string& topic, const std::string& type, const std::string& definition) override {
    if (topics_.size() >= std::numeric_limits<std::uint16_t>::max())
      throw InputError(db_->name() + ": more than 65535 topics");
    const auto id = static_cast<std::uint16_t>(topics_.size() + 1);
    run(insertTopic_, [&] {
      insertTopic_.bind(1, std::int64_t{id});
      insertTopic_.bind(2, topic);
      insertTopic_.bind(3, type);
    });
    if (definedTypes_.insert(type).second) run(insertDefinition_, [&] {
        insertDefinition_.bind(1, type);
        insertDefinition_.bind(2, definition);
      });
    Rosbag2Topic t;
    t.name = topic;
    t.type = type;
    topics_.push_back(t);
    spans_.emplace_back();
    return id;
  }

  void write(std::uint16_t channel, Nanoseconds logTime, Nanoseconds, std::uint32_t, const std::uint8_t* data,
             std::size_t size) override {
    if (channel == 0 || channel > topics_.size())
      throw InputError(db_->name() + ": message for channel " + std::to_string(channel) + ", which was never added");
    run(insertMessage_, [&] {
      insertMessage_.bind(1, std::int64_t{channel});
      insertMessage_.bind(2, logTime);
      insertMessage_.bindBlob(3, data, size);
    });
    spans_[channel - 1u].add(logTime);
    all_.add(logTime);
    batchBytes_ += size;
    if (++batchMessages_ >= kBatchMessages || batchBytes_ >= kBatchBytes) {
      db_->exec("COMMIT; BEGIN");
      batchMessages_ = batchBytes_ = 0;
    }
  }

  void close() override {
    if (closed_) return;
    closed_ = true;
    const Rosbag2Metadata m = metadata();
    db_->exec("COMMIT");
    SqliteStatement row(*db_, "INSERT INTO metadata(metadata_version, metadata) VALUES(?, ?)");
    row.bind(1, std::int64_t{m.version});
    row.bind(2, rosbag2MetadataYaml(m, false));
    row.step();
    db_->exec("PRAGMA journal_mode = DELETE");
    writeRosbag2Metadata((fs::path(directory_) / "metadata.yaml").string(), m);
  }

 private:
  template <class Bind>
  static void run(SqliteStatement& s, Bind bind) {
    s.reset();
    bind();
    s.step();
  }

  Rosbag2Metadata metadata() const {
    Rosbag2Metadata m;
    m.startingTime = all_.start();
    m.duration = all_.duration();
    m.messageCount = all_.count;
    m.topics = topics_;
    for (std::size_t i = 0; i < topics_.size(); ++i) m.topics[i].messageCount = spans_[i].count;
    m.relativeFilePaths = {file_};
    m.files = {{file_, all_.start(), all_.duration(), all_.count}};
    return m;
  }

  std::string directory_;
  std::string file_;
  std::unique_ptr<SqliteDatabase> db_;
  SqliteStatement insertTopic_, insertDefinition_, insertMessage_;
  std::vector<Rosbag2Topic> topics_;
  std::vector<Span> spans_;
  std::set<std::string> definedTypes_;
  Span all_;
  std::uint64_t batchMessages_ = 0, batchBytes_ = 0;
  bool closed_ = false;
};

}  // namespace

std::unique_ptr<ContainerWriter> createSqliteWriter(const std::string& directory) {
  return std::make_unique<SqliteWriter>(directory);
}

}  // namespace thermomap::drivers::bag

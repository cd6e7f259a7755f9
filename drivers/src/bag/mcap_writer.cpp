// Writes MCAP files as rosbag2 does (profile "ros2", schemas "ros2msg", messages "cdr"), laid
// out for every reader: Schema and Channel records in the data section before the first chunk
// that uses them; zstd chunks of a few MiB, each followed by its MessageIndex records; DataEnd
// with the data section's CRC; a summary of Schema, Channel, Statistics and ChunkIndex groups
// with their SummaryOffset records; the Footer with the summary's CRC. The layout follows
// https://mcap.dev/spec field by field.
#include "bag/mcap_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

#include "drivers/compression.hpp"
#include "bag/mcap_records.hpp"
#include "core/error.hpp"

namespace thermomap::drivers::bag {
namespace {

using namespace mcap;

// The QoS a rosbag2 recorder stores for a topic (offered_qos_profiles, required by the ros2
// profile): reliable, volatile, automatic liveliness, durations at their defaults.
constexpr const char* kQosProfiles =
    "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 0\n    nsec: 0\n"
    "  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n"
    "    nsec: 0\n  avoid_ros_namespace_conventions: false";

// Little-endian record bytes; begin() writes an opcode and a length that end() fills in.
class Records {
 public:
  std::vector<std::uint8_t> bytes;

  template <typename T>
  void put(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void time(Nanoseconds t) { put(static_cast<std::uint64_t>(t)); }
  void raw(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + n);
  }
  void string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  std::size_t begin(std::uint8_t op) {
    put(op);
    put(std::uint64_t{0});
    return bytes.size();
  }
  void end(std::size_t body) {
    const std::uint64_t length = bytes.size() - body;
    for (std::size_t i = 0; i < 8; ++i) bytes[body - 8 + i] = static_cast<std::uint8_t>(length >> (8 * i));
  }
  // A uint32 byte-length prefix for a map or array whose entries follow; close with endPrefix.
  std::size_t beginPrefix() {
    put(std::uint32_t{0});
    return bytes.size();
  }
  void endPrefix(std::size_t start) {
    const auto n = static_cast<std::uint32_t>(bytes.size() - start);
    for (std::size_t i = 0; i < 4; ++i) bytes[start - 4 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  }
  void clear() { bytes.clear(); }
};

struct SchemaDef {
  std::uint16_t id;
  std::string name, definition;
};
struct ChannelDef {
  std::uint16_t id, schemaId;
  std::string topic;
};
struct ChunkIndexDef {
  Nanoseconds start, end;
  std::uint64_t offset, length;
  std::map<std::uint16_t, std::uint64_t> indexOffsets;
  std::uint64_t indexLength, compressedSize, uncompressedSize;
};

void schemaRecord(Records& r, const SchemaDef& s) {
  const std::size_t b = r.begin(kSchema);
  r.put(s.id);
  r.string(s.name);
  r.string("ros2msg");
  r.string(s.definition);
  r.end(b);
}

void channelRecord(Records& r, const ChannelDef& c) {
  const std::size_t b = r.begin(kChannel);
  r.put(c.id);
  r.put(c.schemaId);
  r.string(c.topic);
  r.string("cdr");
  const std::size_t m = r.beginPrefix();
  r.string("offered_qos_profiles");
  r.string(kQosProfiles);
  r.endPrefix(m);
  r.end(b);
}

class McapWriter : public ContainerWriter {
 public:
  McapWriter(const std::string& path, const McapWriterOptions& options) : path_(path), options_(options) {
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) throw InputError(path + ": cannot create: " + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    Records head;
    head.raw(kMagic, sizeof kMagic);
    const std::size_t b = head.begin(kHeader);
    head.string("ros2");
    head.string("thermomap");
    head.end(b);
    emit(head);
  }

  // Without close() (an exception on the way), the messages so far still reach the file as
  // whole chunks: a reader salvages them.
  ~McapWriter() override {
    if (!file_) return;
    try {
      flushChunk();
    } catch (const std::exception&) {
    }
    std::fclose(file_);
  }

  std::uint16_t addChannel(const std::string& topic, const std::string& type, const std::string& definition) override {
    for (const ChannelDef& c : channels_)
      if (c.topic == topic && schemas_[c.schemaId - 1].name == type) return c.id;
    auto schema = std::find_if(schemas_.begin(), schemas_.end(),
                               [&](const SchemaDef& s) { return s.name == type && s.definition == definition; });
    if (schema == schemas_.end()) {
      schemas_.push_back({static_cast<std::uint16_t>(schemas_.size() + 1), type, definition});
      schemaRecord(definitions_, schemas_.back());
      schema = schemas_.end() - 1;
    }
    channels_.push_back({static_cast<std::uint16_t>(channels_.size() + 1), schema->id, topic});
    channelRecord(definitions_, channels_.back());
    return channels_.back().id;
  }

  void write(std::uint16_t channel, Nanoseconds logTime, Nanoseconds publishTime, std::uint32_t sequence,
             const std::uint8_t* data, std::size_t size) override {
    if (channel == 0 || channel > channels_.size())
      throw InputError(path_ + ": a message for channel " + std::to_string(channel) + ", which was never added");
    const std::uint64_t offset = chunk_.bytes.size();
    const std::size_t b = chunk_.begin(kMessage);
    chunk_.put(channel);
    chunk_.put(sequence);
    chunk_.time(logTime);
    chunk_.time(publishTime);
    chunk_.raw(data, size);
    chunk_.end(b);
    messageIndex_[channel].push_back({logTime, offset});
    chunkStart_ = chunkMessages_ == 0 ? logTime : std::min(chunkStart_, logTime);
    chunkEnd_ = chunkMessages_ == 0 ? logTime : std::max(chunkEnd_, logTime);
    ++chunkMessages_;
    start_ = messages_ == 0 ? logTime : std::min(start_, logTime);
    end_ = messages_ == 0 ? logTime : std::max(end_, logTime);
    ++messages_;
    ++channelCounts_[channel];
    if (chunk_.bytes.size() >= options_.chunkSize) flushChunk();
  }

  void close() override {
    if (!file_) throw InputError(path_ + ": the MCAP file is already closed");
    flushChunk();
    emit(definitions_);
    definitions_.clear();
    Records end;
    const std::size_t b = end.begin(kDataEnd);
    end.put(dataCrc_);
    end.end(b);
    emit(end);
    inData_ = false;
    writeSummary();
    const bool failed = std::fclose(file_) != 0;
    file_ = nullptr;
    if (failed) throw InputError(path_ + ": cannot write: " + std::strerror(errno));
  }

 private:
  void emit(const Records& r) {
    if (r.bytes.empty()) return;
    if (std::fwrite(r.bytes.data(), 1, r.bytes.size(), file_) != r.bytes.size())
      throw InputError(path_ + ": cannot write: " + std::strerror(errno));
    if (inData_) dataCrc_ = crc32(r.bytes.data(), r.bytes.size(), dataCrc_);
    position_ += r.bytes.size();
  }

  void flushChunk() {
    if (chunkMessages_ == 0) return;
    emit(definitions_);  // the chunk's channels come before it
    definitions_.clear();
    // Level 1: a live recording compresses on the machine that reads the sensors; against zstd's
    // default level 3 it writes 1.8x faster for 8 % more bytes (bench_bags, docs/performance.md).
    const std::vector<std::uint8_t> compressed = zstdCompress(chunk_.bytes.data(), chunk_.bytes.size(), 1);
    ChunkIndexDef index{chunkStart_, chunkEnd_, position_, 0, {}, 0, compressed.size(), chunk_.bytes.size()};
    Records r;
    const std::size_t b = r.begin(kChunk);
    r.time(chunkStart_);
    r.time(chunkEnd_);
    r.put(static_cast<std::uint64_t>(chunk_.bytes.size()));
    r.put(crc32(chunk_.bytes.data(), chunk_.bytes.size()));
    r.string("zstd");
    r.put(static_cast<std::uint64_t>(compressed.size()));
    r.raw(compressed.data(), compressed.size());
    r.end(b);
    index.length = r.bytes.size();
    for (auto& [channel, entries] : messageIndex_) {
      std::sort(entries.begin(), entries.end());
      index.indexOffsets[channel] = index.offset + r.bytes.size();
      const std::size_t m = r.begin(kMessageIndex);
      r.put(channel);
      const std::size_t a = r.beginPrefix();
      for (const auto& [t, offset] : entries) {
        r.time(t);
        r.put(offset);
      }
      r.endPrefix(a);
      r.end(m);
    }
    index.indexLength = r.bytes.size() - index.length;
    emit(r);
    chunkIndexes_.push_back(std::move(index));
    chunk_.clear();
    messageIndex_.clear();
    chunkMessages_ = 0;
  }

  // Schema, Channel, Statistics and ChunkIndex groups, their SummaryOffsets, Footer, magic.
  void writeSummary() {
    const std::uint64_t summaryStart = position_;
    Records s;
    std::vector<std::pair<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>>> groups;
    auto group = [&](std::uint8_t op, auto&& writeRecords) {
      const std::size_t begin = s.bytes.size();
      writeRecords();
      if (s.bytes.size() > begin) groups.push_back({op, {summaryStart + begin, s.bytes.size() - begin}});
    };
    group(kSchema, [&] {
      for (const SchemaDef& d : schemas_) schemaRecord(s, d);
    });
    group(kChannel, [&] {
      for (const ChannelDef& c : channels_) channelRecord(s, c);
    });
    group(kStatistics, [&] { statisticsRecord(s); });
    group(kChunkIndex, [&] {
      for (const ChunkIndexDef& c : chunkIndexes_) chunkIndexRecord(s, c);
    });
    const std::uint64_t offsetsStart = summaryStart + s.bytes.size();
    for (const auto& [op, range] : groups) {
      const std::size_t b = s.begin(kSummaryOffset);
      s.put(op);
      s.put(range.first);
      s.put(range.second);
      s.end(b);
    }
    s.put(kFooter);
    s.put(kFooterContent);
    s.put(summaryStart);
    s.put(offsetsStart);
    s.put(crc32(s.bytes.data(), s.bytes.size()));
    s.raw(kMagic, sizeof kMagic);
    emit(s);
  }

  void statisticsRecord(Records& r) const {
    const std::size_t b = r.begin(kStatistics);
    r.put(messages_);
    r.put(static_cast<std::uint16_t>(schemas_.size()));
    r.put(static_cast<std::uint32_t>(channels_.size()));
    r.put(std::uint32_t{0});  // attachments
    r.put(std::uint32_t{0});  // metadata
    r.put(static_cast<std::uint32_t>(chunkIndexes_.size()));
    r.time(messages_ ? start_ : 0);
    r.time(messages_ ? end_ : 0);
    const std::size_t m = r.beginPrefix();
    for (const auto& [channel, count] : channelCounts_) {
      r.put(channel);
      r.put(count);
    }
    r.endPrefix(m);
    r.end(b);
  }

  static void chunkIndexRecord(Records& r, const ChunkIndexDef& c) {
    const std::size_t b = r.begin(kChunkIndex);
    r.time(c.start);
    r.time(c.end);
    r.put(c.offset);
    r.put(c.length);
    const std::size_t m = r.beginPrefix();
    for (const auto& [channel, offset] : c.indexOffsets) {
      r.put(channel);
      r.put(offset);
    }
    r.endPrefix(m);
    r.put(c.indexLength);
    r.string("zstd");
    r.put(c.compressedSize);
    r.put(c.uncompressedSize);
    r.end(b);
  }

  std::string path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
  std::uint32_t dataCrc_ = 0;
  bool inData_ = true;
  Records definitions_;  // Schema and Channel records waiting for the next chunk
  Records chunk_;        // the open chunk's uncompressed records
  std::map<std::uint16_t, std::vector<std::pair<Nanoseconds, std::uint64_t>>> messageIndex_;
  Nanoseconds chunkStart_ = 0, chunkEnd_ = 0;
  std::uint64_t chunkMessages_ = 0;
  std::vector<SchemaDef> schemas_;  // id = index + 1
  std::vector<ChannelDef> channels_;
  std::vector<ChunkIndexDef> chunkIndexes_;
  std::uint64_t messages_ = 0;
  Nanoseconds start_ = 0, end_ = 0;
  std::map<std::uint16_t, std::uint64_t> channelCounts_;
};

}  // namespace

std::unique_ptr<ContainerWriter> createMcapWriter(const std::string& path, const McapWriterOptions& options) {
  return std::make_unique<McapWriter>(path, options);
}

std::unique_ptr<ContainerWriter> createMcapWriter(const std::string& path) { return createMcapWriter(path, {}); }

}  // namespace thermomap::drivers::bag

#include "ros/bag_check.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <vector>

#include "core/error.hpp"

namespace thermomap::drivers::ros {
namespace {

constexpr std::uint8_t kMessageData = 0x02, kBagHeader = 0x03, kIndexData = 0x04, kChunk = 0x05,
                       kChunkInfo = 0x06, kConnection = 0x07;

struct Corrupt {
  std::string what;
};

std::uint32_t u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
std::uint64_t u64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

// A record header: "name=value" fields, each prefixed by its uint32 length.
using Fields = std::map<std::string, std::string>;

Fields parseFields(const std::uint8_t* p, std::size_t n) {
  Fields f;
  while (n > 0) {
    if (n < 4) throw Corrupt{"record header field length cut off"};
    const std::uint32_t len = u32(p);
    p += 4;
    n -= 4;
    if (len > n) throw Corrupt{"record header field longer than its header"};
    const auto* s = reinterpret_cast<const char*>(p);
    const void* eq = std::memchr(s, '=', len);
    if (!eq) throw Corrupt{"record header field without '='"};
    const std::size_t k = static_cast<std::size_t>(static_cast<const char*>(eq) - s);
    f[std::string(s, k)] = std::string(s + k + 1, len - k - 1);
    p += len;
    n -= len;
  }
  return f;
}

std::uint8_t opOf(const Fields& f) {
  auto it = f.find("op");
  if (it == f.end() || it->second.size() != 1) throw Corrupt{"record without op"};
  return static_cast<std::uint8_t>(it->second[0]);
}

const std::string& field(const Fields& f, const char* name, std::size_t size) {
  auto it = f.find(name);
  if (it == f.end() || it->second.size() != size) throw Corrupt{std::string("record without a valid ") + name + " field"};
  return it->second;
}

// Record starts inside an uncompressed chunk, each record within the chunk.
std::set<std::uint32_t> walkChunk(const std::vector<std::uint8_t>& chunk) {
  std::set<std::uint32_t> starts;
  std::size_t pos = 0;
  while (pos < chunk.size()) {
    if (chunk.size() - pos < 4) throw Corrupt{"chunk record cut off"};
    const std::uint32_t headerLen = u32(chunk.data() + pos);
    if (headerLen > chunk.size() - pos - 4 || chunk.size() - pos - 4 - headerLen < 4)
      throw Corrupt{"chunk record header longer than its chunk"};
    const Fields f = parseFields(chunk.data() + pos + 4, headerLen);
    const std::uint8_t op = opOf(f);
    if (op != kMessageData && op != kConnection) throw Corrupt{"chunk holds a record that is neither message nor connection"};
    const std::uint32_t dataLen = u32(chunk.data() + pos + 4 + headerLen);
    if (dataLen > chunk.size() - pos - 8 - headerLen) throw Corrupt{"chunk record data longer than its chunk"};
    starts.insert(static_cast<std::uint32_t>(pos));
    pos += 8 + std::size_t{headerLen} + dataLen;
  }
  return starts;
}

std::vector<std::uint8_t> decompress(const Fields& f, std::vector<std::uint8_t>& data) {
  const std::string& compression = f.count("compression") ? f.at("compression") : std::string("none");
  const std::uint32_t size = u32(reinterpret_cast<const std::uint8_t*>(field(f, "size", 4).data()));
  if (compression == "none") {
    if (size != data.size()) throw Corrupt{"uncompressed chunk whose size field disagrees with its data"};
    return std::move(data);
  }
  if (size > (1u << 30)) throw Corrupt{"chunk larger than 1 GiB"};
  std::vector<std::uint8_t> out(size);
  unsigned int outSize = size;
  if (compression == "bz2") {
    if (BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &outSize, reinterpret_cast<char*>(data.data()),
                                   static_cast<unsigned int>(data.size()), 0, 0) != BZ_OK)
      throw Corrupt{"bz2 chunk that does not decompress"};
  } else if (compression == "lz4") {
    if (roslz4_buffToBuffDecompress(reinterpret_cast<char*>(data.data()), static_cast<unsigned int>(data.size()),
                                    reinterpret_cast<char*>(out.data()), &outSize) != ROSLZ4_OK)
      throw Corrupt{"lz4 chunk that does not decompress"};
  } else {
    throw Corrupt{"chunk compression '" + compression + "' unknown"};
  }
  if (outSize != size) throw Corrupt{"chunk that decompresses to a size other than its size field"};
  return out;
}

void check(std::ifstream& in, std::uint64_t fileSize) {
  char magic[13];
  if (!in.read(magic, 13) || std::memcmp(magic, "#ROSBAG V2.0\n", 13) != 0)
    throw Corrupt{"not a ROS1 bag of format 2.0 (no '#ROSBAG V2.0' line)"};
  std::uint64_t pos = 13, indexPos = 0;
  std::set<std::uint64_t> recordStarts, chunkStarts;
  std::set<std::uint32_t> lastChunkRecords;
  std::vector<std::uint64_t> chunkInfoTargets;
  bool sawHeader = false;
  std::vector<std::uint8_t> header, data;
  while (pos < fileSize) {
    std::uint8_t len[4];
    if (fileSize - pos < 4 || !in.read(reinterpret_cast<char*>(len), 4)) throw Corrupt{"record cut off"};
    const std::uint32_t headerLen = u32(len);
    if (headerLen > fileSize - pos - 4) throw Corrupt{"record header runs past the end of the file"};
    header.resize(headerLen);
    if (!in.read(reinterpret_cast<char*>(header.data()), headerLen) || !in.read(reinterpret_cast<char*>(len), 4))
      throw Corrupt{"record cut off"};
    const std::uint32_t dataLen = u32(len);
    if (dataLen > fileSize - pos - 8 - headerLen) throw Corrupt{"record data runs past the end of the file"};
    const Fields f = parseFields(header.data(), header.size());
    const std::uint8_t op = opOf(f);
    recordStarts.insert(pos);
    const bool needData = op == kChunk || op == kIndexData || op == kConnection;
    if (needData) {
      data.resize(dataLen);
      if (!in.read(reinterpret_cast<char*>(data.data()), dataLen)) throw Corrupt{"record cut off"};
    } else {
      in.seekg(static_cast<std::streamoff>(dataLen), std::ios::cur);
    }
    switch (op) {
      case kBagHeader:
        indexPos = u64(reinterpret_cast<const std::uint8_t*>(field(f, "index_pos", 8).data()));
        sawHeader = true;
        break;
      case kChunk: {
        chunkStarts.insert(pos);
        const std::vector<std::uint8_t> chunk = decompress(f, data);
        lastChunkRecords = walkChunk(chunk);
        break;
      }
      case kIndexData: {
        const std::uint32_t count = u32(reinterpret_cast<const std::uint8_t*>(field(f, "count", 4).data()));
        if (std::uint64_t{count} * 12 != dataLen) throw Corrupt{"index record whose count disagrees with its size"};
        for (std::uint32_t i = 0; i < count; ++i)
          if (!lastChunkRecords.count(u32(data.data() + 12 * i + 8)))
            throw Corrupt{"index entry that points at no record of its chunk"};
        break;
      }
      case kChunkInfo:
        chunkInfoTargets.push_back(u64(reinterpret_cast<const std::uint8_t*>(field(f, "chunk_pos", 8).data())));
        break;
      case kConnection:
        parseFields(data.data(), data.size());
        break;
      case kMessageData: break;
      default: throw Corrupt{"record of unknown op " + std::to_string(op)};
    }
    pos += 8 + std::uint64_t{headerLen} + dataLen;
  }
  if (!sawHeader) throw Corrupt{"no bag header record"};
  if (indexPos == 0) throw Corrupt{"unindexed bag (not closed by its writer)"};
  if (!recordStarts.count(indexPos)) throw Corrupt{"bag header's index_pos points at no record (cut off?)"};
  for (std::uint64_t c : chunkInfoTargets)
    if (!chunkStarts.count(c)) throw Corrupt{"chunk info that points at no chunk"};
}

}  // namespace

void checkBagStructure(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open bag");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  try {
    check(in, size);
  } catch (const Corrupt& c) {
    throw InputError(path + ": corrupt bag: " + c.what);
  }
}

}  // namespace thermomap::drivers::ros

#include "bag/mcap_chunk.hpp"

#include <algorithm>

#include "drivers/compression.hpp"
#include "bag/mcap_records.hpp"
#include "core/error.hpp"

namespace thermomap::drivers::bag::mcap {
namespace {

// Decompressed into a buffer of the declared size where that size is plausible for the
// compressed bytes (what real writers produce), else into one that grows with the output,
// never past the declared size: a chunk that claims more than it holds costs only what it holds.
std::vector<std::uint8_t> decompress(ByteSource& source, const ChunkInfo& chunk, const std::string& where) {
  std::vector<std::uint8_t> stored = source.read(chunk.recordsOffset, static_cast<std::size_t>(chunk.recordsSize));
  if (chunk.compression.empty()) return stored;
  if (chunk.uncompressedSize == 0) return {};  // an empty chunk: its CRC, if any, still applies
  if (chunk.cut) {
    // What the bytes present can make, never past what the whole chunk declares.
    const std::size_t limit = static_cast<std::size_t>(
        std::min(chunk.uncompressedSize, maxUncompressed(chunk.compression, chunk.recordsSize)));
    return chunk.compression == "zstd" ? zstdDecompressPrefix(stored.data(), stored.size(), limit)
                                       : lz4FrameDecompressPrefix(stored.data(), stored.size(), limit);
  }
  const std::size_t limit = static_cast<std::size_t>(chunk.uncompressedSize);
  const bool plausible = chunk.uncompressedSize <= 64 * chunk.recordsSize + (1 << 20);
  const std::size_t expected = plausible ? limit : SIZE_MAX;
  std::vector<std::uint8_t> out = chunk.compression == "zstd"
                                      ? zstdDecompress(stored.data(), stored.size(), limit, where, expected)
                                      : lz4FrameDecompress(stored.data(), stored.size(), limit, where, expected);
  if (out.size() != limit)
    throw InputError(where + ": its records decompressed to " + std::to_string(out.size()) + " bytes, not the " +
                     std::to_string(limit) + " its uncompressed_size declares");
  return out;
}

// "FILE: Message record at byte 12 of the records of the Chunk record at byte 345", built only
// for an error or a rare record (a chunk may hold tens of thousands of messages).
std::string innerWhere(const std::string& file, const std::string& chunkWhere, std::uint8_t op, std::size_t pos) {
  return file + ": " + opName(op) + " record at byte " + std::to_string(pos) + " of the records of the " + chunkWhere;
}

// The record at `pos`, added to `out`; returns where the next one starts.
std::size_t splitOne(ChunkRecords& out, std::size_t pos, const std::string& file, const std::string& chunkWhere) {
  const std::vector<std::uint8_t>& b = out.bytes;
  const std::uint8_t op = b[pos];
  if (b.size() - pos < kRecordPrefix)
    throw InputError(innerWhere(file, chunkWhere, op, pos) + ": its opcode and length run past the chunk's " +
                     std::to_string(b.size()) + " bytes of records");
  const std::uint64_t length = loadLittle<std::uint64_t>(&b[pos + 1]);
  if (length > b.size() - pos - kRecordPrefix)
    throw InputError(innerWhere(file, chunkWhere, op, pos) + ": its length " + std::to_string(length) +
                     " runs past the chunk's " + std::to_string(b.size()) + " bytes of records");
  const std::uint8_t* body = b.data() + pos + kRecordPrefix;
  const std::size_t size = static_cast<std::size_t>(length);
  if (op == kSchema) {
    out.schemas.push_back(parseSchema(body, size, innerWhere(file, chunkWhere, op, pos)));
  } else if (op == kChannel) {
    out.channels.push_back(parseChannel(body, size, innerWhere(file, chunkWhere, op, pos)));
  } else if (op == kMessage) {
    if (size < kMessageFields)
      throw InputError(innerWhere(file, chunkWhere, op, pos) + ": " + std::to_string(size) +
                       " bytes, fewer than its 22 bytes of fields");
    ChunkMessage m;
    m.offset = pos;
    m.channel = loadLittle<std::uint16_t>(body);
    m.sequence = loadLittle<std::uint32_t>(body + 2);
    m.logTime = static_cast<Nanoseconds>(loadLittle<std::uint64_t>(body + 6));
    m.publishTime = static_cast<Nanoseconds>(loadLittle<std::uint64_t>(body + 14));
    m.data = body + kMessageFields;
    m.size = size - kMessageFields;
    out.messages.push_back(m);
  }
  return pos + kRecordPrefix + size;
}

// The records of a cut chunk end at the first one that is partial, unreadable or of opcode 0
// (a zero-filled tail): with no CRC to vouch for them, what follows is not guessed at.
void split(ChunkRecords& out, const std::string& file, const std::string& chunkWhere, bool cut) {
  for (std::size_t pos = 0; pos < out.bytes.size();) {
    if (cut && out.bytes[pos] == 0) return;
    try {
      pos = splitOne(out, pos, file, chunkWhere);
    } catch (const InputError&) {
      if (!cut) throw;
      return;
    }
  }
}

}  // namespace

ChunkRecords readChunk(ByteSource& source, const ChunkInfo& chunk) {
  const std::string chunkWhere = "Chunk record at byte " + std::to_string(chunk.offset);
  const std::string where = source.name() + ": " + chunkWhere;
  ChunkRecords out;
  out.bytes = decompress(source, chunk, where);
  if (chunk.crc != 0 && !chunk.cut) {  // a cut chunk's CRC is of records the file no longer holds
    const std::uint32_t computed = crc32(out.bytes.data(), out.bytes.size());
    if (computed != chunk.crc)
      throw InputError(where + ": CRC mismatch of its uncompressed records (stored " + std::to_string(chunk.crc) +
                       ", computed " + std::to_string(computed) + ")");
  }
  split(out, source.name(), chunkWhere, chunk.cut);
  return out;
}

}  // namespace thermomap::drivers::bag::mcap

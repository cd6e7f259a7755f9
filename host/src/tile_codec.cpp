#include "tile_codec.hpp"

#include <zlib.h>

#include <bit>
#include <cstring>

#include "core/error.hpp"

namespace thermomap::host {
namespace {

static_assert(std::endian::native == std::endian::little, "tile records are stored little-endian as in memory");

struct PackedRecord {
  std::uint64_t key;
  std::uint32_t time[2], geo[4], colour[4], temp[4], extra[4];
};
static_assert(sizeof(PackedRecord) == kTileRecordBytes);

void put(std::uint32_t* out, const glm::uvec4& v) {
  for (int i = 0; i < 4; ++i) out[i] = v[i];
}
glm::uvec4 get(const std::uint32_t* in) { return {in[0], in[1], in[2], in[3]}; }

}  // namespace

std::vector<std::uint8_t> encodeTileRecords(const std::vector<gpu::VoxelRecord>& records) {
  std::vector<std::uint8_t> out(records.size() * kTileRecordBytes);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const gpu::VoxelRecord& r = records[i];
    PackedRecord p{};
    p.key = r.key;
    p.time[0] = r.time.x;
    p.time[1] = r.time.y;
    put(p.geo, r.geo);
    put(p.colour, r.colour);
    put(p.temp, r.temp);
    put(p.extra, r.extra);
    std::memcpy(out.data() + i * kTileRecordBytes, &p, kTileRecordBytes);
  }
  return out;
}

std::vector<gpu::VoxelRecord> decodeTileRecords(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  if (bytes.size() % kTileRecordBytes != 0)
    throw InputError(what + ": " + std::to_string(bytes.size()) + " bytes are not whole records of " +
                     std::to_string(kTileRecordBytes));
  std::vector<gpu::VoxelRecord> out(bytes.size() / kTileRecordBytes);
  for (std::size_t i = 0; i < out.size(); ++i) {
    PackedRecord p;
    std::memcpy(&p, bytes.data() + i * kTileRecordBytes, kTileRecordBytes);
    gpu::VoxelRecord& r = out[i];
    r.key = p.key;
    r.time = {p.time[0], p.time[1]};
    r.geo = get(p.geo);
    r.colour = get(p.colour);
    r.temp = get(p.temp);
    r.extra = get(p.extra);
  }
  return out;
}

std::uint32_t crc32Of(const std::vector<std::uint8_t>& bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t done = 0;
  while (done < bytes.size()) {  // crc32 takes a uInt length
    const auto n = static_cast<uInt>(std::min<std::size_t>(bytes.size() - done, 1u << 30));
    crc = crc32(crc, bytes.data() + done, n);
    done += n;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace thermomap::host

#pragma once
// A tile's voxel records as bytes (docs/formats.md, the tile store): 80 bytes a record, little-
// endian: key (u64), time (u32 x2), geo, colour, temp, extra (u32 x4 each), in key order.
#include <cstdint>
#include <string>
#include <vector>

#include "gpu/voxel_map.hpp"

namespace thermomap::host {

inline constexpr std::size_t kTileRecordBytes = 80;

std::vector<std::uint8_t> encodeTileRecords(const std::vector<gpu::VoxelRecord>& records);
// InputError("<what>: ...") when the size is not a whole number of records.
std::vector<gpu::VoxelRecord> decodeTileRecords(const std::vector<std::uint8_t>& bytes, const std::string& what);
std::uint32_t crc32Of(const std::vector<std::uint8_t>& bytes);

}  // namespace thermomap::host

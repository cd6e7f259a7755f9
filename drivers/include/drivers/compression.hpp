#pragma once
// The compressions that ROS 2 bags and the tile store use: zstd (MCAP chunks, rosbag2's
// per-message and per-file compression, tiles) and LZ4 frames (MCAP chunks). Every decompression is bounded by `limit` bytes, so a
// corrupt size never becomes a huge allocation; errors are InputError("<what>: ...").
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace thermomap::drivers {

// A zstd frame (or frames) whose decompressed size is at most `limit`. With `expected` set the
// result must be exactly that long (an MCAP chunk's uncompressed_size).
std::vector<std::uint8_t> zstdDecompress(const std::uint8_t* data, std::size_t size, std::size_t limit,
                                         const std::string& what, std::size_t expected = SIZE_MAX);
// What the bytes of zstd data cut short decode to: the output of every call to
// ZSTD_decompressStream until the input is used up, the data turns out corrupt, or `limit`
// bytes are out. Never throws on the data; what follows a corrupt byte is not guessed at.
std::vector<std::uint8_t> zstdDecompressPrefix(const std::uint8_t* data, std::size_t size, std::size_t limit);
// A zstd file streamed into the file `out`, at most `limit` bytes (a .db3.zstd). Returns false
// when the compressed data ends early (what came before it is in `out`); throws InputError
// naming `in` on corrupt data or output past the limit.
bool zstdDecompressFile(const std::string& in, const std::string& out, std::uint64_t limit);
std::vector<std::uint8_t> zstdCompress(const std::uint8_t* data, std::size_t size, int level = 3);

std::vector<std::uint8_t> lz4FrameDecompress(const std::uint8_t* data, std::size_t size, std::size_t limit,
                                             const std::string& what, std::size_t expected = SIZE_MAX);
// The same for an LZ4 frame cut short: its whole blocks (and what LZ4F hands out of a stored
// block already), up to `limit` bytes.
std::vector<std::uint8_t> lz4FrameDecompressPrefix(const std::uint8_t* data, std::size_t size, std::size_t limit);
std::vector<std::uint8_t> lz4FrameCompress(const std::uint8_t* data, std::size_t size);

}  // namespace thermomap::drivers

#include "drivers/compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <fstream>
#include <memory>

#include "core/error.hpp"

namespace thermomap::drivers {
namespace {

void checkLength(std::size_t got, std::size_t expected, const std::string& what) {
  if (expected != SIZE_MAX && got != expected)
    throw InputError(what + ": decompressed to " + std::to_string(got) + " bytes, not the " +
                     std::to_string(expected) + " it declares");
}

// A first output buffer for `size` compressed bytes, grown as the output comes.
std::size_t initialSize(std::size_t size, std::size_t limit) {
  return std::min(limit, std::max<std::size_t>(size * 4, 1 << 16));
}

}  // namespace

std::vector<std::uint8_t> zstdDecompress(const std::uint8_t* data, std::size_t size, std::size_t limit,
                                         const std::string& what, std::size_t expected) {
  if (expected != SIZE_MAX && expected > limit)
    throw InputError(what + ": declares " + std::to_string(expected) + " uncompressed bytes, over the limit of " +
                     std::to_string(limit));
  const std::unique_ptr<ZSTD_DStream, decltype(&ZSTD_freeDStream)> stream(ZSTD_createDStream(), ZSTD_freeDStream);
  std::vector<std::uint8_t> out;
  // Grows as the data decompresses, never past the limit: the frame header's size is not trusted.
  out.resize(std::min(limit, expected != SIZE_MAX ? expected : std::max<std::size_t>(size * 4, 1 << 16)));
  ZSTD_inBuffer in{data, size, 0};
  std::size_t produced = 0, last = 1;
  while (in.pos < in.size || last != 0) {
    if (produced == out.size()) {
      if (out.size() >= limit) throw InputError(what + ": decompresses to more than " + std::to_string(limit) + " bytes");
      out.resize(std::min(limit, out.size() * 2));
    }
    ZSTD_outBuffer o{out.data(), out.size(), produced};
    last = ZSTD_decompressStream(stream.get(), &o, &in);
    if (ZSTD_isError(last)) throw InputError(what + ": zstd: " + ZSTD_getErrorName(last));
    produced = o.pos;
    if (in.pos == in.size && last != 0 && o.pos < o.size) throw InputError(what + ": zstd data is truncated");
  }
  out.resize(produced);
  checkLength(produced, expected, what);
  return out;
}

std::vector<std::uint8_t> zstdDecompressPrefix(const std::uint8_t* data, std::size_t size, std::size_t limit) {
  const std::unique_ptr<ZSTD_DStream, decltype(&ZSTD_freeDStream)> stream(ZSTD_createDStream(), ZSTD_freeDStream);
  std::vector<std::uint8_t> out(initialSize(size, limit));
  ZSTD_inBuffer in{data, size, 0};
  std::size_t produced = 0;
  while (produced < limit) {
    if (produced == out.size()) out.resize(std::min(limit, out.size() * 2));
    ZSTD_outBuffer o{out.data(), out.size(), produced};
    if (ZSTD_isError(ZSTD_decompressStream(stream.get(), &o, &in))) break;  // that call's output dropped too
    produced = o.pos;
    // All input taken and room left over: zstd holds nothing more back.
    if (in.pos == in.size && o.pos < o.size) break;
  }
  out.resize(produced);
  return out;
}

bool zstdDecompressFile(const std::string& in, const std::string& out, std::uint64_t limit) {
  std::ifstream src(in, std::ios::binary);
  std::ofstream dst(out, std::ios::binary | std::ios::trunc);
  if (!src) throw InputError(in + ": cannot open");
  if (!dst) throw InputError(out + ": cannot create the decompressed copy of " + in);
  const std::unique_ptr<ZSTD_DStream, decltype(&ZSTD_freeDStream)> stream(ZSTD_createDStream(), ZSTD_freeDStream);
  std::vector<char> inBuf(ZSTD_DStreamInSize()), outBuf(ZSTD_DStreamOutSize());
  std::uint64_t consumed = 0, produced = 0;
  std::size_t last = 1;  // 0 once a frame has ended
  while (src) {
    src.read(inBuf.data(), static_cast<std::streamsize>(inBuf.size()));
    ZSTD_inBuffer input{inBuf.data(), static_cast<std::size_t>(src.gcount()), 0};
    while (input.pos < input.size) {
      ZSTD_outBuffer output{outBuf.data(), outBuf.size(), 0};
      last = ZSTD_decompressStream(stream.get(), &output, &input);
      if (ZSTD_isError(last))
        throw InputError(in + ": zstd data corrupt near compressed byte " + std::to_string(consumed + input.pos) + ": " +
                         ZSTD_getErrorName(last));
      produced += output.pos;
      if (produced > limit)
        throw InputError(in + ": decompresses to more than " + std::to_string(limit) + " bytes, more than its size justifies");
      dst.write(outBuf.data(), static_cast<std::streamsize>(output.pos));
    }
    consumed += input.size;
  }
  // Flush what the decoder still holds once the input has run out.
  while (last != 0) {
    ZSTD_inBuffer input{nullptr, 0, 0};
    ZSTD_outBuffer output{outBuf.data(), outBuf.size(), 0};
    const std::size_t hint = ZSTD_decompressStream(stream.get(), &output, &input);
    if (ZSTD_isError(hint) || output.pos == 0) break;
    last = hint;
    produced += output.pos;
    if (produced > limit) throw InputError(in + ": decompresses to more than " + std::to_string(limit) + " bytes");
    dst.write(outBuf.data(), static_cast<std::streamsize>(output.pos));
  }
  dst.close();
  if (!dst) throw InputError(out + ": cannot write the decompressed copy of " + in);
  return last == 0;
}

std::vector<std::uint8_t> zstdCompress(const std::uint8_t* data, std::size_t size, int level) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(size));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), data, size, level);
  if (ZSTD_isError(n)) throw InputError(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::vector<std::uint8_t> lz4FrameDecompress(const std::uint8_t* data, std::size_t size, std::size_t limit,
                                             const std::string& what, std::size_t expected) {
  if (expected != SIZE_MAX && expected > limit)
    throw InputError(what + ": declares " + std::to_string(expected) + " uncompressed bytes, over the limit of " +
                     std::to_string(limit));
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) throw InputError(what + ": lz4: no context");
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw, LZ4F_freeDecompressionContext);
  std::vector<std::uint8_t> out(std::min(limit, expected != SIZE_MAX ? expected : std::max<std::size_t>(size * 4, 1 << 16)));
  std::size_t consumed = 0, produced = 0, hint = 1;
  while (hint != 0) {
    if (produced == out.size()) {
      if (out.size() >= limit) throw InputError(what + ": decompresses to more than " + std::to_string(limit) + " bytes");
      out.resize(std::min(limit, out.size() * 2));
    }
    std::size_t dst = out.size() - produced, src = size - consumed;
    hint = LZ4F_decompress(ctx.get(), out.data() + produced, &dst, data + consumed, &src, nullptr);
    if (LZ4F_isError(hint)) throw InputError(what + ": lz4: " + LZ4F_getErrorName(hint));
    consumed += src;
    produced += dst;
    if (hint != 0 && consumed == size && dst == 0) throw InputError(what + ": lz4 data is truncated");
  }
  out.resize(produced);
  checkLength(produced, expected, what);
  return out;
}

std::vector<std::uint8_t> lz4FrameDecompressPrefix(const std::uint8_t* data, std::size_t size, std::size_t limit) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) return {};
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw, LZ4F_freeDecompressionContext);
  std::vector<std::uint8_t> out(initialSize(size, limit));
  std::size_t consumed = 0, produced = 0;
  while (produced < limit) {
    if (produced == out.size()) out.resize(std::min(limit, out.size() * 2));
    std::size_t dst = out.size() - produced, src = size - consumed;
    const std::size_t hint = LZ4F_decompress(ctx.get(), out.data() + produced, &dst, data + consumed, &src, nullptr);
    if (LZ4F_isError(hint)) break;  // that call's output dropped too
    consumed += src;
    produced += dst;
    // The frame's end, or all input taken and room left over: LZ4F holds nothing more back.
    if (hint == 0 || (consumed == size && produced < out.size()) || (src == 0 && dst == 0)) break;
  }
  out.resize(produced);
  return out;
}

std::vector<std::uint8_t> lz4FrameCompress(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> out(LZ4F_compressFrameBound(size, nullptr));
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), data, size, nullptr);
  if (LZ4F_isError(n)) throw InputError(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

}  // namespace thermomap::drivers

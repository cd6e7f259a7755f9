// PCD v0.7 clouds: the header, then DATA ascii, binary or binary_compressed (LZF, field-major).
#include <algorithm>
#include <cstring>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>

#include "cloud_readers.hpp"
#include "core/error.hpp"
#include "host/cloud_io.hpp"

namespace thermomap::host {

namespace {

// LZF's longest back reference (3 bytes) expands to 264 bytes: the most that a compressed block
// can decode to, checked before anything of the announced size is allocated.
constexpr std::size_t kLzfMaxExpansion = 88;

// An ascii value takes at least one character and one separator (the last one in the file may
// go without), so `bytes` of ascii data hold at most this many values.
std::size_t maxAsciiValues(std::size_t bytes) { return bytes / 2 + bytes % 2; }

// A scalar of PCD TYPE `kind` (F, U, I) and SIZE `size` bytes at p (little-endian), as double.
double scalarAt(const std::uint8_t* p, char kind, int size) {
  std::uint8_t b[8];
  std::memcpy(b, p, static_cast<std::size_t>(size));
  if (kind == 'F') {
    if (size == 4) {
      float f;
      std::memcpy(&f, b, 4);
      return f;
    }
    double d;
    std::memcpy(&d, b, 8);
    return d;
  }
  if (kind == 'U') {
    std::uint64_t u = 0;
    std::memcpy(&u, b, static_cast<std::size_t>(size));
    return static_cast<double>(u);
  }
  std::int64_t v = 0;
  std::memcpy(&v, b, static_cast<std::size_t>(size));
  const int shift = 64 - 8 * size;
  return static_cast<double>((v << shift) >> shift);  // sign-extend
}

struct Field {
  std::string name;
  char kind = 'F';
  int size = 4;
  int count = 1;
};

class PcdReader {
 public:
  explicit PcdReader(const std::filesystem::path& path) : path_(path), bytes_(readFileBytes(path)) {}

  std::vector<glm::vec4> read() {
    parseHeader();
    layOut();
    checkCount();
    std::vector<glm::vec4> out(points_);
    if (data_ == "ascii") asciiBody(out);
    else if (data_ == "binary") binaryBody(out);
    else compressedBody(out);
    return out;
  }

 private:
  InputError bad(const std::string& why) const { return InputError("PCD '" + path_.string() + "': " + why); }

  // The header lines up to DATA; POINTS defaults to WIDTH x HEIGHT.
  void parseHeader() {
    while (data_.empty()) {
      if (pos_ >= bytes_.size()) throw bad("header ends before DATA");
      const auto nl = std::find(bytes_.begin() + static_cast<std::ptrdiff_t>(pos_), bytes_.end(), '\n');
      std::string line(bytes_.begin() + static_cast<std::ptrdiff_t>(pos_), nl);
      pos_ = static_cast<std::size_t>(nl - bytes_.begin()) + 1;
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      std::string key;
      ls >> key;
      headerLine(key, {std::istream_iterator<std::string>(ls), {}});
    }
    if (points_ == 0) {
      if (height_ != 0 && width_ > std::numeric_limits<std::size_t>::max() / height_)
        throw bad("WIDTH " + std::to_string(width_) + " x HEIGHT " + std::to_string(height_) + " overflows");
      points_ = width_ * height_;
    }
    pos_ = std::min(pos_, bytes_.size());  // DATA may be the last line, without a newline
  }

  void headerLine(const std::string& key, const std::vector<std::string>& items) {
    if (key == "FIELDS") {
      for (const auto& n : items) fields_.push_back({n});
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (items.size() != fields_.size())
        throw bad(key + " has " + std::to_string(items.size()) + " entries for " + std::to_string(fields_.size()) +
                  " fields");
      for (std::size_t i = 0; i < items.size(); ++i) {
        if (key == "TYPE") {
          fields_[i].kind = items[i].empty() ? '?' : items[i][0];
          continue;
        }
        try {
          (key == "SIZE" ? fields_[i].size : fields_[i].count) = std::stoi(items[i]);
        } catch (...) {
          throw bad("bad " + key + " entry '" + items[i] + "'");
        }
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::size_t v = 0;
      try {
        v = items.empty() ? 0 : std::stoull(items[0]);
      } catch (...) {
        throw bad("bad " + key);
      }
      (key == "WIDTH" ? width_ : key == "HEIGHT" ? height_ : points_) = v;
    } else if (key == "DATA") {
      data_ = items.empty() ? "?" : items[0];
    }
  }

  // Each field's offset in a point, the point's size, and which fields are x y z intensity.
  void layOut() {
    for (std::size_t i = 0; i < fields_.size(); ++i) {
      const Field& f = fields_[i];
      if (!((f.kind == 'F' && (f.size == 4 || f.size == 8)) ||
            ((f.kind == 'U' || f.kind == 'I') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8))) ||
          f.count < 1)
        throw bad("field '" + f.name + "' has an unsupported TYPE/SIZE/COUNT");
      offset_.push_back(stride_);
      stride_ += static_cast<std::size_t>(f.size) * static_cast<std::size_t>(f.count);  // no int overflow
      valuesPerPoint_ += static_cast<std::size_t>(f.count);
      const int k = static_cast<int>(i);
      if (f.name == "x") wanted_[0] = k;
      if (f.name == "y") wanted_[1] = k;
      if (f.name == "z") wanted_[2] = k;
      if (f.name == "intensity") wanted_[3] = k;
    }
    if (wanted_[0] < 0 || wanted_[1] < 0 || wanted_[2] < 0) throw bad("no x y z fields");
  }

  // The header's POINTS is checked against the data really there before the points are
  // allocated: a corrupt count must be an error naming it, not gigabytes or a bare bad_alloc.
  void checkCount() {
    const std::size_t dataBytes = bytes_.size() - pos_;
    const std::string announced = "POINTS " + std::to_string(points_);
    if (data_ == "ascii") {
      if (points_ > maxAsciiValues(dataBytes) / valuesPerPoint_)
        throw bad(announced + " of " + std::to_string(valuesPerPoint_) + " values cannot fit in the " +
                  std::to_string(dataBytes) + " bytes of ascii data (each value takes at least 2 bytes)");
    } else if (data_ == "binary") {
      if (points_ > dataBytes / stride_)
        throw bad(announced + " of " + std::to_string(stride_) + " bytes is more than the " +
                  std::to_string(dataBytes) + " bytes of binary data hold (" + std::to_string(dataBytes / stride_) +
                  " points)");
    } else if (data_ == "binary_compressed") {
      checkCompressedSizes(dataBytes, announced);
    } else {
      throw bad("unsupported DATA '" + data_ + "' (ascii, binary, binary_compressed)");
    }
  }

  void checkCompressedSizes(std::size_t dataBytes, const std::string& announced) {
    if (dataBytes < 8) throw bad("binary_compressed data has no size words");
    std::memcpy(&compressed_, &bytes_[pos_], 4);
    std::memcpy(&raw_, &bytes_[pos_ + 4], 4);
    if (compressed_ > dataBytes - 8)
      throw bad("binary_compressed compressed size " + std::to_string(compressed_) + " exceeds the " +
                std::to_string(dataBytes - 8) + " bytes after the size words");
    if (points_ > std::numeric_limits<std::uint32_t>::max() / stride_ || raw_ != points_ * stride_)
      throw bad("binary_compressed uncompressed size " + std::to_string(raw_) + " does not match " + announced +
                " of " + std::to_string(stride_) + " bytes");
    if (raw_ / kLzfMaxExpansion > compressed_)
      throw bad("binary_compressed uncompressed size " + std::to_string(raw_) + " (" + announced + " of " +
                std::to_string(stride_) + " bytes) cannot come from " + std::to_string(compressed_) +
                " compressed bytes (LZF expands at most " + std::to_string(kLzfMaxExpansion) + "x)");
  }

  void setPoint(std::vector<glm::vec4>& out, std::size_t p, int field, double v) const {
    for (int c = 0; c < 4; ++c)
      if (field == wanted_[c]) {
        out[p][c] = static_cast<float>(v);
        return;
      }
  }

  bool isWanted(std::size_t field) const {
    return std::find(std::begin(wanted_), std::end(wanted_), static_cast<int>(field)) != std::end(wanted_);
  }

  // Whitespace-separated values, point by point; of a field of COUNT > 1 the first is used.
  void asciiBody(std::vector<glm::vec4>& out) const {
    std::istringstream in(std::string(bytes_.begin() + static_cast<std::ptrdiff_t>(pos_), bytes_.end()));
    for (std::size_t p = 0; p < points_; ++p)
      for (std::size_t f = 0; f < fields_.size(); ++f)
        for (int c = 0; c < fields_[f].count; ++c) {
          std::string tok;
          if (!(in >> tok))
            throw bad("ascii data ends at point " + std::to_string(p) + " of " + std::to_string(points_));
          double v = 0;
          try {
            v = tok == "nan" || tok == "NaN" ? std::numeric_limits<double>::quiet_NaN() : std::stod(tok);
          } catch (...) {
            throw bad("bad number '" + tok + "' at point " + std::to_string(p));
          }
          if (c == 0) setPoint(out, p, static_cast<int>(f), v);
        }
  }

  // Point-major records of `stride_` bytes.
  void binaryBody(std::vector<glm::vec4>& out) const {
    for (std::size_t p = 0; p < points_; ++p)
      for (int f : wanted_)
        if (f >= 0) {
          const Field& field = fields_[std::size_t(f)];
          setPoint(out, p, f, scalarAt(&bytes_[pos_ + p * stride_ + offset_[std::size_t(f)]], field.kind, field.size));
        }
  }

  // LZF-compressed, field-major: all values of field 0, then field 1, ...
  void compressedBody(std::vector<glm::vec4>& out) const {
    std::vector<std::uint8_t> soa;
    try {
      soa = lzfDecompress(&bytes_[pos_ + 8], compressed_, raw_);
    } catch (const InputError& e) {
      throw bad(e.what());
    }
    std::size_t base = 0;
    for (std::size_t f = 0; f < fields_.size(); ++f) {
      const std::size_t fb = static_cast<std::size_t>(fields_[f].size) * static_cast<std::size_t>(fields_[f].count);
      if (isWanted(f))
        for (std::size_t p = 0; p < points_; ++p)
          setPoint(out, p, static_cast<int>(f), scalarAt(&soa[base + p * fb], fields_[f].kind, fields_[f].size));
      base += fb * points_;
    }
  }

  std::filesystem::path path_;
  std::vector<std::uint8_t> bytes_;
  std::size_t pos_ = 0;  // the header's end, then the data's start
  std::vector<Field> fields_;
  std::size_t points_ = 0, width_ = 0, height_ = 1;
  std::string data_;
  std::size_t stride_ = 0, valuesPerPoint_ = 0;
  std::vector<std::size_t> offset_;
  int wanted_[4] = {-1, -1, -1, -1};  // the fields of x y z intensity, -1 where absent
  std::uint32_t compressed_ = 0, raw_ = 0;
};

}  // namespace

std::vector<glm::vec4> readPcd(const std::filesystem::path& path) { return PcdReader(path).read(); }

std::vector<std::uint8_t> lzfDecompress(const std::uint8_t* in, std::size_t size, std::size_t expected) {
  if (expected / kLzfMaxExpansion > size)
    throw InputError("corrupt LZF data: " + std::to_string(expected) + " bytes expected from " + std::to_string(size) +
                     " compressed bytes, more than LZF's " + std::to_string(kLzfMaxExpansion) + "x expansion");
  std::vector<std::uint8_t> out;
  out.reserve(expected);
  std::size_t ip = 0;
  while (ip < size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (ip + len > size) throw InputError("corrupt LZF data: literal run past the end");
      if (out.size() + len > expected) throw InputError("corrupt LZF data: output longer than expected");
      out.insert(out.end(), in + ip, in + ip + len);
      ip += len;
    } else {  // back reference
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= size) throw InputError("corrupt LZF data: truncated length");
        len += in[ip++];
      }
      len += 2;
      if (ip >= size) throw InputError("corrupt LZF data: truncated offset");
      const std::size_t back = ((ctrl & 0x1fu) << 8) + in[ip++] + 1;
      if (back > out.size()) throw InputError("corrupt LZF data: reference before the start");
      if (out.size() + len > expected) throw InputError("corrupt LZF data: output longer than expected");
      std::size_t from = out.size() - back;
      for (std::size_t k = 0; k < len; ++k) out.push_back(out[from + k]);  // may overlap: byte by byte
    }
  }
  if (out.size() != expected)
    throw InputError("corrupt LZF data: " + std::to_string(out.size()) + " bytes, expected " + std::to_string(expected));
  return out;
}

}  // namespace thermomap::host

#pragma once
// A bounds-checked reader of ROS1 serialized messages (little-endian PODs, uint32-length-prefixed
// strings and arrays, time as uint32 sec + uint32 nsec). Every read past the end throws
// InputError("truncated <what>"), so corrupt sizes never read outside the buffer.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "core/time.hpp"

namespace thermomap::drivers::ros {

struct Bytes {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

class WireReader {
 public:
  WireReader(const std::uint8_t* data, std::size_t size, const char* message) : p_(data), n_(size), what_(message) {}

  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    advance(sizeof(T));
    return v;
  }
  std::string string() {
    const Bytes b = bytes(1);
    return std::string(reinterpret_cast<const char*>(b.data), b.size);
  }
  // A variable-length array: uint32 element count, then the elements of `elementSize` bytes each.
  Bytes bytes(std::size_t elementSize) {
    const std::uint64_t count = pod<std::uint32_t>();
    const std::uint64_t total = count * elementSize;
    need(total);
    const Bytes b{p_, static_cast<std::size_t>(total)};
    advance(static_cast<std::size_t>(total));
    return b;
  }
  std::uint32_t arrayLength() { return pod<std::uint32_t>(); }
  Bytes fixed(std::size_t n) {
    need(n);
    const Bytes b{p_, n};
    advance(n);
    return b;
  }
  Nanoseconds time() {
    const std::uint32_t sec = pod<std::uint32_t>(), nsec = pod<std::uint32_t>();
    return static_cast<Nanoseconds>(sec) * kNanosecondsPerSecond + nsec;
  }
  std::size_t remaining() const { return n_; }

 private:
  void need(std::uint64_t n) const {
    if (n > n_) throw InputError(std::string("truncated ") + what_);
  }
  void advance(std::size_t n) {
    if (n) p_ += n;  // p_ may be null for an empty buffer
    n_ -= n;
  }
  const std::uint8_t* p_;
  std::size_t n_;
  const char* what_;
};

struct Header {
  Nanoseconds stamp = 0;
  std::string frameId;
};

inline Header readHeader(WireReader& r) {
  Header h;
  r.pod<std::uint32_t>();  // seq
  h.stamp = r.time();
  h.frameId = r.string();
  return h;
}

}  // namespace thermomap::drivers::ros

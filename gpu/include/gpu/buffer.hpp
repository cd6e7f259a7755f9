#pragma once
// Storage buffers. Memory is host-visible and mapped where the device has such device-local
// memory (lavapipe, unified memory on embedded GPUs, resizable BAR); elsewhere it is device-local
// and upload/download go through staging copies. A buffer larger than the device's
// maxStorageBufferRange is refused; ChunkedBuffer splits such data into bindable chunks.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace thermomap::gpu {

class Context;

class RawBuffer {
 public:
  RawBuffer(Context& context, std::size_t bytes, std::string label);
  ~RawBuffer();
  RawBuffer(RawBuffer&&) noexcept;
  RawBuffer& operator=(RawBuffer&&) noexcept;

  std::size_t bytes() const { return bytes_; }
  const std::string& label() const;
  bool mapped() const;  // host-visible: mappedData() is valid and coherent
  void* mappedData() const;

  // Synchronous transfers (staged where not mapped). Do not call while a Stream that writes this
  // buffer is in flight.
  void upload(const void* data, std::size_t bytes, std::size_t offset = 0);
  void download(void* data, std::size_t bytes, std::size_t offset = 0) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
  std::size_t bytes_ = 0;
};

template <class T>
class Buffer : public RawBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "GPU buffers hold trivially copyable types");

 public:
  Buffer(Context& context, std::size_t count, std::string label)
      : RawBuffer(context, count * sizeof(T), std::move(label)), count_(count) {}

  using RawBuffer::download;  // byte-level transfers stay available
  using RawBuffer::upload;

  std::size_t size() const { return count_; }
  // Direct view of mapped memory; empty where the buffer is not host-visible.
  std::span<T> span() const {
    return mapped() ? std::span<T>(static_cast<T*>(mappedData()), count_) : std::span<T>();
  }
  void upload(std::span<const T> values, std::size_t first = 0) {
    RawBuffer::upload(values.data(), values.size_bytes(), first * sizeof(T));
  }
  void download(std::span<T> out, std::size_t first = 0) const {
    RawBuffer::download(out.data(), out.size_bytes(), first * sizeof(T));
  }
  std::vector<T> download() const {
    std::vector<T> out(count_);
    download(std::span<T>(out));
    return out;
  }

 private:
  std::size_t count_;
};

// Data larger than one binding may address, split into buffers of at most chunkSize elements
// (the largest count that fits maxStorageBufferRange unless the caller asks for less).
template <class T>
class ChunkedBuffer {
 public:
  ChunkedBuffer(Context& context, std::size_t count, std::string label, std::size_t chunkSize = 0);

  std::size_t size() const { return count_; }
  std::size_t chunkSize() const { return chunkSize_; }
  std::size_t chunkCount() const { return chunks_.size(); }
  Buffer<T>& chunk(std::size_t i) { return chunks_[i]; }
  const Buffer<T>& chunk(std::size_t i) const { return chunks_[i]; }

  void upload(std::span<const T> values) {
    for (std::size_t i = 0; i < chunks_.size(); ++i)
      chunks_[i].upload(values.subspan(i * chunkSize_, chunks_[i].size()));
  }
  std::vector<T> download() const {
    std::vector<T> out(count_);
    for (std::size_t i = 0; i < chunks_.size(); ++i)
      chunks_[i].download(std::span<T>(out).subspan(i * chunkSize_, chunks_[i].size()));
    return out;
  }

 private:
  std::size_t count_ = 0;
  std::size_t chunkSize_ = 0;
  std::vector<Buffer<T>> chunks_;
};

// The element count of the largest buffer of elementBytes-sized elements the device can bind.
std::size_t maxBindableElements(const Context& context, std::size_t elementBytes);

template <class T>
ChunkedBuffer<T>::ChunkedBuffer(Context& context, std::size_t count, std::string label,
                                std::size_t chunkSize)
    : count_(count) {
  const std::size_t limit = maxBindableElements(context, sizeof(T));
  chunkSize_ = chunkSize == 0 || chunkSize > limit ? limit : chunkSize;
  const std::size_t chunks = count == 0 ? 1 : (count + chunkSize_ - 1) / chunkSize_;
  chunks_.reserve(chunks);
  for (std::size_t i = 0; i < chunks; ++i)
    chunks_.emplace_back(context, std::min(chunkSize_, count - i * chunkSize_),
                         label + "[" + std::to_string(i) + "]");
}

}  // namespace thermomap::gpu

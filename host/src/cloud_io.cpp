#include "host/cloud_io.hpp"

#include <cctype>
#include <fstream>
#include <iterator>
#include <new>
#include <stdexcept>
#include <string>

#include "cloud_readers.hpp"
#include "core/error.hpp"

namespace thermomap::host {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A bad_alloc (a huge but self-consistent file) names the file instead of escaping bare.
template <class Read>
auto namingFileOnAllocationFailure(const std::string& what, const std::filesystem::path& path, Read read) {
  try {
    return read();
  } catch (const std::bad_alloc&) {
    throw InputError(what + " '" + path.string() + "': out of memory while reading it");
  } catch (const std::length_error&) {
    throw InputError(what + " '" + path.string() + "': out of memory while reading it");
  }
}

std::vector<glm::vec4> parseCloud(const std::filesystem::path& path) {
  const std::string e = lower(path.extension().string());
  if (e == ".pcd") return readPcd(path);
  if (e == ".bin") return readKittiBin(path);
  if (e == ".ply") return readPlyCloud(path);
  throw InputError("cloud '" + path.string() + "': unknown extension (use .pcd, .ply or .bin)");
}

}  // namespace

std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open '" + path.string() + "'");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::vector<glm::vec4> readCloud(const std::filesystem::path& path) {
  return namingFileOnAllocationFailure("cloud", path, [&] { return parseCloud(path); });
}

}  // namespace thermomap::host

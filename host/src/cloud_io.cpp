#include "host/cloud_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <new>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "host/map_export.hpp"
#include "ply_table.hpp"

namespace thermomap::host {

namespace {

std::vector<std::uint8_t> slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open '" + path.string() + "'");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A scalar of PLY/PCD type `type` (size bytes) at p, as double.
double scalarAt(const std::uint8_t* p, char kind, int size, bool bigEndian) {
  std::uint8_t b[8];
  std::memcpy(b, p, static_cast<std::size_t>(size));
  if (bigEndian) std::reverse(b, b + size);
  if (kind == 'F') {
    if (size == 4) { float f; std::memcpy(&f, b, 4); return f; }
    double d; std::memcpy(&d, b, 8); return d;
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

// An ascii value takes at least one character and one separator (the last one in the file may
// go without), so `bytes` of ascii data hold at most this many values.
std::size_t maxAsciiValues(std::size_t bytes) { return bytes / 2 + bytes % 2; }

// LZF's longest back reference (3 bytes) expands to 264 bytes: the most that a compressed block
// can decode to, checked before anything of the announced size is allocated.
constexpr std::size_t kLzfMaxExpansion = 88;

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

std::vector<glm::vec4> readPcd(const std::filesystem::path& path) {
  const auto bytes = slurp(path);
  std::size_t pos = 0;
  std::vector<Field> fields;
  std::size_t points = 0, width = 0, height = 1;
  std::string data;
  const auto bad = [&](const std::string& why) { return InputError("PCD '" + path.string() + "': " + why); };
  while (data.empty()) {
    if (pos >= bytes.size()) throw bad("header ends before DATA");
    const auto nl = std::find(bytes.begin() + static_cast<std::ptrdiff_t>(pos), bytes.end(), '\n');
    std::string line(bytes.begin() + static_cast<std::ptrdiff_t>(pos), nl);
    pos = static_cast<std::size_t>(nl - bytes.begin()) + 1;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    std::vector<std::string> items{std::istream_iterator<std::string>(ls), {}};
    if (key == "FIELDS") {
      for (auto& n : items) fields.push_back({n});
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (items.size() != fields.size()) throw bad(key + " has " + std::to_string(items.size()) + " entries for " +
                                                   std::to_string(fields.size()) + " fields");
      for (std::size_t i = 0; i < items.size(); ++i) {
        if (key == "TYPE") fields[i].kind = items[i].empty() ? '?' : items[i][0];
        else {
          try {
            (key == "SIZE" ? fields[i].size : fields[i].count) = std::stoi(items[i]);
          } catch (...) {
            throw bad("bad " + key + " entry '" + items[i] + "'");
          }
        }
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::size_t v = 0;
      try {
        v = items.empty() ? 0 : std::stoull(items[0]);
      } catch (...) {
        throw bad("bad " + key);
      }
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = v;
    } else if (key == "DATA") {
      data = items.empty() ? "?" : items[0];
    }
  }
  if (points == 0) {
    if (height != 0 && width > std::numeric_limits<std::size_t>::max() / height)
      throw bad("WIDTH " + std::to_string(width) + " x HEIGHT " + std::to_string(height) + " overflows");
    points = width * height;
  }
  std::size_t stride = 0, valuesPerPoint = 0;
  int ix = -1, iy = -1, iz = -1, ii = -1;
  std::vector<std::size_t> offset;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const Field& f = fields[i];
    if (!((f.kind == 'F' && (f.size == 4 || f.size == 8)) ||
          ((f.kind == 'U' || f.kind == 'I') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8))) ||
        f.count < 1)
      throw bad("field '" + f.name + "' has an unsupported TYPE/SIZE/COUNT");
    offset.push_back(stride);
    stride += static_cast<std::size_t>(f.size) * static_cast<std::size_t>(f.count);  // no int overflow
    valuesPerPoint += static_cast<std::size_t>(f.count);
    const int k = static_cast<int>(i);
    if (f.name == "x") ix = k;
    if (f.name == "y") iy = k;
    if (f.name == "z") iz = k;
    if (f.name == "intensity") ii = k;
  }
  if (ix < 0 || iy < 0 || iz < 0) throw bad("no x y z fields");
  pos = std::min(pos, bytes.size());  // DATA may be the last line, without a newline
  const std::size_t dataBytes = bytes.size() - pos;
  // The header's POINTS is checked against the data really there before the points are
  // allocated: a corrupt count must be an error naming it, not gigabytes or a bare bad_alloc.
  const std::string announced = "POINTS " + std::to_string(points);
  std::uint32_t compressed = 0, raw = 0;
  if (data == "ascii") {
    if (points > maxAsciiValues(dataBytes) / valuesPerPoint)
      throw bad(announced + " of " + std::to_string(valuesPerPoint) + " values cannot fit in the " +
                std::to_string(dataBytes) + " bytes of ascii data (each value takes at least 2 bytes)");
  } else if (data == "binary") {
    if (points > dataBytes / stride)
      throw bad(announced + " of " + std::to_string(stride) + " bytes is more than the " + std::to_string(dataBytes) +
                " bytes of binary data hold (" + std::to_string(dataBytes / stride) + " points)");
  } else if (data == "binary_compressed") {
    if (dataBytes < 8) throw bad("binary_compressed data has no size words");
    std::memcpy(&compressed, &bytes[pos], 4);
    std::memcpy(&raw, &bytes[pos + 4], 4);
    if (compressed > dataBytes - 8)
      throw bad("binary_compressed compressed size " + std::to_string(compressed) + " exceeds the " +
                std::to_string(dataBytes - 8) + " bytes after the size words");
    if (points > std::numeric_limits<std::uint32_t>::max() / stride || raw != points * stride)
      throw bad("binary_compressed uncompressed size " + std::to_string(raw) + " does not match " + announced +
                " of " + std::to_string(stride) + " bytes");
    if (raw / kLzfMaxExpansion > compressed)
      throw bad("binary_compressed uncompressed size " + std::to_string(raw) + " (" + announced + " of " +
                std::to_string(stride) + " bytes) cannot come from " + std::to_string(compressed) +
                " compressed bytes (LZF expands at most " + std::to_string(kLzfMaxExpansion) + "x)");
  } else {
    throw bad("unsupported DATA '" + data + "' (ascii, binary, binary_compressed)");
  }
  std::vector<glm::vec4> out(points);
  const auto setPoint = [&](std::size_t p, int field, double v) {
    if (field == ix) out[p].x = static_cast<float>(v);
    else if (field == iy) out[p].y = static_cast<float>(v);
    else if (field == iz) out[p].z = static_cast<float>(v);
    else if (field == ii) out[p].w = static_cast<float>(v);
  };
  const int wanted[4] = {ix, iy, iz, ii};
  if (data == "ascii") {
    std::istringstream in(std::string(bytes.begin() + static_cast<std::ptrdiff_t>(pos), bytes.end()));
    for (std::size_t p = 0; p < points; ++p)
      for (std::size_t f = 0; f < fields.size(); ++f)
        for (int c = 0; c < fields[f].count; ++c) {
          std::string tok;
          if (!(in >> tok)) throw bad("ascii data ends at point " + std::to_string(p) + " of " + std::to_string(points));
          double v = 0;
          try {
            v = tok == "nan" || tok == "NaN" ? std::numeric_limits<double>::quiet_NaN() : std::stod(tok);
          } catch (...) {
            throw bad("bad number '" + tok + "' at point " + std::to_string(p));
          }
          if (c == 0) setPoint(p, static_cast<int>(f), v);
        }
  } else if (data == "binary") {
    for (std::size_t p = 0; p < points; ++p)
      for (int f : wanted)
        if (f >= 0) setPoint(p, f, scalarAt(&bytes[pos + p * stride + offset[std::size_t(f)]], fields[std::size_t(f)].kind,
                                            fields[std::size_t(f)].size, false));
  } else {
    std::vector<std::uint8_t> soa;
    try {
      soa = lzfDecompress(&bytes[pos + 8], compressed, raw);
    } catch (const InputError& e) {
      throw bad(e.what());
    }
    // Field-major: all values of field 0, then field 1, ...
    std::size_t base = 0;
    for (std::size_t f = 0; f < fields.size(); ++f) {
      const std::size_t fb = static_cast<std::size_t>(fields[f].size) * static_cast<std::size_t>(fields[f].count);
      if (std::find(std::begin(wanted), std::end(wanted), int(f)) != std::end(wanted))
        for (std::size_t p = 0; p < points; ++p)
          setPoint(p, static_cast<int>(f), scalarAt(&soa[base + p * fb], fields[f].kind, fields[f].size, false));
      base += fb * points;
    }
  }
  return out;
}

}  // namespace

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

namespace {

PlyVertices parsePlyVertices(const std::filesystem::path& path) {
  const auto bytes = slurp(path);
  const auto bad = [&](const std::string& why) { return InputError("PLY '" + path.string() + "': " + why); };
  std::size_t pos = 0;
  const auto nextLine = [&]() {
    if (pos >= bytes.size()) throw bad("header ends before end_header");
    const auto nl = std::find(bytes.begin() + static_cast<std::ptrdiff_t>(pos), bytes.end(), '\n');
    std::string line(bytes.begin() + static_cast<std::ptrdiff_t>(pos), nl);
    pos = static_cast<std::size_t>(nl - bytes.begin()) + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return line;
  };
  if (nextLine() != "ply") throw bad("not a PLY file (no 'ply' magic)");
  std::string format;
  struct Prop { std::string name; char kind; int size; };
  struct Element { std::string name; std::size_t count; std::vector<Prop> props; bool hasList = false; };
  std::vector<Element> elements;
  while (true) {
    std::istringstream ls(nextLine());
    std::string key;
    ls >> key;
    if (key == "end_header") break;
    if (key == "format") ls >> format;
    else if (key == "element") {
      Element e;
      if (!(ls >> e.name >> e.count)) throw bad("bad element line");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw bad("property before any element");
      std::string type, name;
      ls >> type;
      if (type == "list") {
        elements.back().hasList = true;
        continue;
      }
      ls >> name;
      static const std::map<std::string, std::pair<char, int>> types = {
          {"char", {'I', 1}},   {"int8", {'I', 1}},    {"uchar", {'U', 1}},  {"uint8", {'U', 1}},
          {"short", {'I', 2}},  {"int16", {'I', 2}},   {"ushort", {'U', 2}}, {"uint16", {'U', 2}},
          {"int", {'I', 4}},    {"int32", {'I', 4}},   {"uint", {'U', 4}},   {"uint32", {'U', 4}},
          {"float", {'F', 4}},  {"float32", {'F', 4}}, {"double", {'F', 8}}, {"float64", {'F', 8}}};
      const auto t = types.find(type);
      if (t == types.end()) throw bad("unknown property type '" + type + "'");
      elements.back().props.push_back({name, t->second.first, t->second.second});
    }
  }
  if (elements.empty() || elements[0].name != "vertex")
    throw bad("the first element must be 'vertex'");
  const Element& v = elements[0];
  if (v.hasList) throw bad("list properties in 'vertex' are not supported");
  const auto hasProp = [&](const char* name) {
    return std::any_of(v.props.begin(), v.props.end(), [&](const Prop& p) { return p.name == name; });
  };
  if (!hasProp("x") || !hasProp("y") || !hasProp("z")) throw bad("vertex has no x y z");
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
    throw bad("unknown format '" + format + "'");
  pos = std::min(pos, bytes.size());  // end_header may be the last line, without a newline
  const std::size_t dataBytes = bytes.size() - pos;
  std::size_t stride = 0;
  for (const Prop& p : v.props) stride += static_cast<std::size_t>(p.size);
  // The announced count is checked against the data really there before the columns are
  // allocated: a corrupt count must be an error naming it, not gigabytes or a bare bad_alloc.
  const std::string announced = "element vertex " + std::to_string(v.count);
  if (format == "ascii" && v.count > maxAsciiValues(dataBytes) / v.props.size())
    throw bad(announced + " of " + std::to_string(v.props.size()) + " properties cannot fit in the " +
              std::to_string(dataBytes) + " bytes of ascii data (each value takes at least 2 bytes)");
  if (format != "ascii" && v.count > dataBytes / stride)
    throw bad("binary data of " + std::to_string(dataBytes) + " bytes holds fewer than the " + std::to_string(v.count) +
              " vertices of " + std::to_string(stride) + " bytes that '" + announced + "' announces");
  PlyVertices out;
  out.count = v.count;
  for (const Prop& p : v.props) out.columns[p.name].resize(v.count);
  if (format == "ascii") {
    std::istringstream in(std::string(bytes.begin() + static_cast<std::ptrdiff_t>(pos), bytes.end()));
    for (std::size_t i = 0; i < v.count; ++i)
      for (const Prop& p : v.props) {
        double d;
        if (!(in >> d)) throw bad("ascii data ends at vertex " + std::to_string(i));
        out.columns[p.name][i] = d;
      }
  } else {
    std::vector<std::vector<double>*> cols;
    for (const Prop& p : v.props) cols.push_back(&out.columns[p.name]);
    const bool big = format == "binary_big_endian";
    for (std::size_t i = 0; i < v.count; ++i) {
      std::size_t off = pos + i * stride;
      for (std::size_t k = 0; k < v.props.size(); ++k) {
        (*cols[k])[i] = scalarAt(&bytes[off], v.props[k].kind, v.props[k].size, big);
        off += static_cast<std::size_t>(v.props[k].size);
      }
    }
  }
  return out;
}

}  // namespace

PlyVertices readPlyVertices(const std::filesystem::path& path) {
  return namingFileOnAllocationFailure("PLY", path, [&] { return parsePlyVertices(path); });
}

namespace {

std::vector<glm::vec4> parseCloud(const std::filesystem::path& path) {
  const std::string e = lower(path.extension().string());
  if (e == ".pcd") return readPcd(path);
  if (e == ".bin") {
    const auto bytes = slurp(path);
    if (bytes.size() % 16 != 0)
      throw InputError("KITTI cloud '" + path.string() + "': " + std::to_string(bytes.size()) +
                       " bytes is not a multiple of 16 (float32 x y z intensity)");
    std::vector<glm::vec4> out(bytes.size() / 16);
    std::memcpy(out.data(), bytes.data(), bytes.size());
    return out;
  }
  if (e == ".ply") {
    const PlyVertices v = readPlyVertices(path);
    std::vector<glm::vec4> out(v.count);
    const auto* x = v.find("x");
    const auto* y = v.find("y");
    const auto* z = v.find("z");
    const auto* in = v.find("intensity");
    for (std::size_t i = 0; i < v.count; ++i)
      out[i] = {float((*x)[i]), float((*y)[i]), float((*z)[i]), in ? float((*in)[i]) : 0.0f};
    return out;
  }
  throw InputError("cloud '" + path.string() + "': unknown extension (use .pcd, .ply or .bin)");
}

}  // namespace

std::vector<glm::vec4> readCloud(const std::filesystem::path& path) {
  return namingFileOnAllocationFailure("cloud", path, [&] { return parseCloud(path); });
}

std::vector<MapPoint> readMapPly(const std::filesystem::path& path) {
  const PlyVertices v = readPlyVertices(path);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto col = [&](const char* name, std::size_t i, double fallback) {
    const auto* c = v.find(name);
    return c ? (*c)[i] : fallback;
  };
  std::vector<MapPoint> out(v.count);
  for (std::size_t i = 0; i < v.count; ++i) {
    MapPoint& p = out[i];
    p.position = {float(col("x", i, 0)), float(col("y", i, 0)), float(col("z", i, 0))};
    p.rgb = {std::uint8_t(col("red", i, 0)), std::uint8_t(col("green", i, 0)), std::uint8_t(col("blue", i, 0))};
    p.temperature = float(col("temperature", i, nan));
    p.temperatureStd = float(col("temperature_std", i, nan));
    p.temperatureMin = float(col("temperature_min", i, nan));
    p.temperatureMax = float(col("temperature_max", i, nan));
    p.hotProbability = float(col("hot_probability", i, 0));
    p.observations = std::uint32_t(col("observations", i, 0));
    p.points = std::uint32_t(col("points", i, 1));
    if (const auto* c = v.find("coloured")) p.rgbSampled = (*c)[i] != 0;
  }
  return out;
}

// ---- YAML -------------------------------------------------------------------------------

namespace {

YAML::Node loadYaml(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open '" + path.string() + "'");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  if (text.rfind("%YAML:", 0) == 0) text.erase(0, text.find('\n'));  // OpenCV's non-standard directive
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError("YAML '" + path.string() + "': " + e.what());
  }
}

// A matrix: opencv-matrix / ROS {rows, cols, data}, a flat list, or a list of rows.
std::vector<double> numbers(const YAML::Node& node, const std::string& where, std::size_t expected) {
  std::vector<double> out;
  try {
    if (node.IsMap()) {
      if (!node["data"]) throw InputError(where + ": no 'data'");
      return numbers(node["data"], where, expected);
    }
    if (!node.IsSequence()) throw InputError(where + ": not a matrix");
    for (const auto& item : node) {
      if (item.IsSequence())
        for (const auto& x : item) out.push_back(x.as<double>());
      else
        out.push_back(item.as<double>());
    }
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": " + e.what());
  }
  if (expected && out.size() != expected)
    throw InputError(where + ": " + std::to_string(out.size()) + " numbers, expected " + std::to_string(expected));
  return out;
}

// ROS camera_info's distortion_model (absent in OpenCV FileStorage: plumb_bob).
std::string distortionModel(const YAML::Node& y, const std::string& where) {
  if (!y["distortion_model"]) return "plumb_bob";
  try {
    return y["distortion_model"].as<std::string>();
  } catch (const YAML::Exception& e) {
    throw InputError(where + " field 'distortion_model': " + e.what());
  }
}

// The core camera is a pinhole with radial-tangential distortion (k1 k2 p1 p2 k3) and no skew.
// A model that reduces to it exactly (rational_polynomial with k4 = k5 = k6 = 0) is read; any
// other is an error rather than a silently different lens.
void checkDistortion(const std::string& where, const std::string& model, const std::vector<double>& D) {
  const std::string field = where + " field 'distortion_coefficients'";
  const bool rationalTail = D.size() == 8 && (D[5] != 0 || D[6] != 0 || D[7] != 0);
  if (model == "plumb_bob") {
    if (D.size() != 4 && D.size() != 5 && D.size() != 8 && D.size() != 0)
      throw InputError(field + ": " + std::to_string(D.size()) + " numbers (4, 5 or 8)");
    if (rationalTail) throw InputError(field + ": the rational model (k4..k6) is not supported");
  } else if (model == "rational_polynomial") {
    if (D.size() != 8)
      throw InputError(field + ": " + std::to_string(D.size()) +
                       " numbers for distortion_model 'rational_polynomial' (8: k1 k2 p1 p2 k3 k4 k5 k6)");
    if (rationalTail)
      throw InputError(field + ": distortion_model 'rational_polynomial' has k4 k5 k6 = " + numberText(D[5]) + " " +
                       numberText(D[6]) + " " + numberText(D[7]) +
                       "; the camera model supports only k1 k2 p1 p2 k3 (k4..k6 must be 0)");
  } else if (model == "equidistant" || model == "fisheye") {
    throw InputError(where + " field 'distortion_model': '" + model +
                     "' (fisheye) is not supported; the camera model is pinhole with radial-tangential distortion");
  } else {
    throw InputError(where + " field 'distortion_model': unknown value '" + model +
                     "' (plumb_bob, or rational_polynomial with k4..k6 = 0)");
  }
}

}  // namespace

CameraModel readCameraYaml(const std::filesystem::path& path) {
  const YAML::Node y = loadYaml(path);
  const std::string f = "camera '" + path.string() + "'";
  CameraModel c;
  for (const char* key : {"image_width", "image_height", "camera_matrix", "distortion_coefficients"})
    if (!y[key]) throw InputError(f + ": missing field '" + key + "'");
  try {
    c.width = y["image_width"].as<int>();
    c.height = y["image_height"].as<int>();
  } catch (const YAML::Exception& e) {
    throw InputError(f + ": image_width/image_height: " + e.what());
  }
  const auto K = numbers(y["camera_matrix"], f + " field 'camera_matrix'", 9);
  if (K[1] != 0)
    throw InputError(f + " field 'camera_matrix': skew K[0][1] = " + numberText(K[1]) +
                     " is not zero; the camera model has no skew");
  const auto D = numbers(y["distortion_coefficients"], f + " field 'distortion_coefficients'", 0);
  checkDistortion(f, distortionModel(y, f), D);
  c.fx = K[0];
  c.fy = K[4];
  c.cx = K[2];
  c.cy = K[5];
  const auto d = [&](std::size_t i) { return i < D.size() ? D[i] : 0.0; };
  c.k1 = d(0);
  c.k2 = d(1);
  c.p1 = d(2);
  c.p2 = d(3);
  c.k3 = d(4);
  try {
    c.validate();
  } catch (const InputError& e) {
    throw InputError(f + ": " + e.what());
  }
  return c;
}

Eigen::Isometry3d readTransformYaml(const std::filesystem::path& path, const std::string& key) {
  const YAML::Node y = loadYaml(path);
  const std::string f = "extrinsic '" + path.string() + "' field '" + key + "'";
  if (!y[key]) throw InputError("extrinsic '" + path.string() + "': missing field '" + key + "'");
  auto m = numbers(y[key], f, 0);
  if (m.size() == 12) m.insert(m.end(), {0, 0, 0, 1});
  if (m.size() != 16) throw InputError(f + ": " + std::to_string(m.size()) + " numbers, expected 16 (4x4) or 12 (3x4)");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = m[std::size_t(r * 4 + c)];
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || std::abs(R.determinant() - 1) > 1e-3 ||
      M.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw InputError(f + ": not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Re-orthonormalise (published calibrations carry ~1e-4 rounding).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

}  // namespace thermomap::host

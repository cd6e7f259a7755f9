#include "core/ply.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <new>
#include <ostream>
#include <stdexcept>

#include "core/atomic_file.hpp"

namespace thermomap::ply {
namespace {

struct TypeInfo {
  std::string_view classic, sized;  // "uchar", "uint8"
  std::size_t size;
};
// Indexed by Type.
constexpr std::array<TypeInfo, 8> kTypes = {{{"char", "int8", 1},
                                             {"uchar", "uint8", 1},
                                             {"short", "int16", 2},
                                             {"ushort", "uint16", 2},
                                             {"int", "int32", 4},
                                             {"uint", "uint32", 4},
                                             {"float", "float32", 4},
                                             {"double", "float64", 8}}};

const TypeInfo& info(Type t) { return kTypes[static_cast<std::size_t>(t)]; }

std::optional<Type> typeNamed(std::string_view name) {
  for (std::size_t i = 0; i < kTypes.size(); ++i)
    if (kTypes[i].classic == name || kTypes[i].sized == name) return static_cast<Type>(i);
  return std::nullopt;
}

bool isInteger(Type t) { return t != Type::Float32 && t != Type::Float64; }

std::string_view formatName(Format f) {
  switch (f) {
    case Format::Ascii: return "ascii";
    case Format::BinaryLittleEndian: return "binary_little_endian";
    case Format::BinaryBigEndian: return "binary_big_endian";
  }
  return "?";
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::optional<std::size_t> unsignedNumber(std::string_view text) {
  std::size_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

// A number as ascii PLY data writes it (a leading '+' allowed, nan and inf too).
std::optional<double> number(std::string_view text) {
  if (!text.empty() && text[0] == '+') text.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return v;
}

// An ascii value takes at least one character and one separator (the last one in the file may
// go without), so `bytes` of ascii data hold at most this many values.
std::size_t maxAsciiValues(std::size_t bytes) { return bytes / 2 + bytes % 2; }

std::string rowName(const Element& e, std::size_t row) {
  return (e.name == "vertex" ? std::string("vertex ") : "'" + e.name + "' row ") + std::to_string(row);
}

// A list length as messages quote it: whole numbers in full.
std::string lengthText(double n) {
  return n == std::floor(n) && std::abs(n) < 9e15 ? std::to_string(static_cast<long long>(n)) : numberText(n);
}

// An ascii value of a float property as the float holds it (as a binary file would give it).
double asFloat(double v) {
  if (std::abs(v) > double(std::numeric_limits<float>::max()) && std::isfinite(v))
    return v < 0 ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  return static_cast<double>(static_cast<float>(v));
}

std::string rowsName(const Element& e) { return e.name == "vertex" ? "vertices" : "'" + e.name + "' rows"; }

template <class T>
double load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

// A binary scalar of type t at p, its bytes swapped first where the file's byte order is not
// this machine's.
double decode(const char* p, Type t, bool swap) {
  char b[8];
  const std::size_t n = info(t).size;
  std::memcpy(b, p, n);
  if (swap) std::reverse(b, b + n);
  switch (t) {
    case Type::Int8: return load<std::int8_t>(b);
    case Type::UInt8: return load<std::uint8_t>(b);
    case Type::Int16: return load<std::int16_t>(b);
    case Type::UInt16: return load<std::uint16_t>(b);
    case Type::Int32: return load<std::int32_t>(b);
    case Type::UInt32: return load<std::uint32_t>(b);
    case Type::Float32: return load<float>(b);
    case Type::Float64: return load<double>(b);
  }
  return 0;
}

// ---- header -------------------------------------------------------------------------------

struct HeaderScan {
  const std::vector<char>& bytes;
  const std::function<InputError(const std::string&)>& bad;
  std::size_t pos = 0, line = 0;

  std::string_view nextLine() {
    if (pos >= bytes.size()) throw bad("header ends before end_header");
    const auto begin = bytes.begin() + static_cast<std::ptrdiff_t>(pos);
    const auto nl = std::find(begin, bytes.end(), '\n');
    std::string_view text(&*begin, static_cast<std::size_t>(nl - begin));
    pos = static_cast<std::size_t>(nl - bytes.begin()) + 1;
    ++line;
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    return text;
  }
  InputError badLine(const std::string& why) const { return bad("header line " + std::to_string(line) + ": " + why); }
};

Property parseProperty(const std::vector<std::string_view>& w, const Element& e, const HeaderScan& scan) {
  const auto typeOf = [&](std::string_view name, const std::string& of) {
    const auto t = typeNamed(name);
    if (!t) throw scan.badLine("unknown property type '" + std::string(name) + "' of " + of);
    return *t;
  };
  Property p;
  if (w.size() >= 2 && w[1] == "list") {
    if (w.size() < 5) throw scan.badLine("bad list property line (property list LENGTHTYPE ITEMTYPE NAME)");
    p.name = w[4];
    const std::string of = "property '" + p.name + "' in element '" + e.name + "'";
    p.listLength = typeOf(w[2], of);
    p.type = typeOf(w[3], of);
    if (!isInteger(*p.listLength))
      throw scan.badLine("list length type '" + std::string(w[2]) + "' of " + of + " is not an integer type");
    return p;
  }
  if (w.size() < 3) throw scan.badLine("bad property line (property TYPE NAME)");
  p.name = w[2];
  p.type = typeOf(w[1], "property '" + p.name + "' in element '" + e.name + "'");
  return p;
}

// Parses the header; `scan.pos` is left just after end_header's line.
Header parseHeader(HeaderScan& scan) {
  if (scan.nextLine() != "ply") throw scan.bad("not a PLY file (no 'ply' magic)");
  Header h;
  bool formatSeen = false;
  while (true) {
    const std::string_view line = scan.nextLine();
    const auto w = words(line);
    if (w.empty()) continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      const std::string name = w.size() >= 2 ? std::string(w[1]) : "";
      if (name == "ascii") h.format = Format::Ascii;
      else if (name == "binary_little_endian") h.format = Format::BinaryLittleEndian;
      else if (name == "binary_big_endian") h.format = Format::BinaryBigEndian;
      else throw scan.badLine("unknown format '" + name + "' (ascii, binary_little_endian, binary_big_endian)");
      formatSeen = true;
    } else if (w[0] == "comment") {
      const std::size_t at = line.find("comment") + 7;
      h.comments.emplace_back(at < line.size() ? line.substr(at + 1) : std::string_view());
    } else if (w[0] == "element") {
      const auto count = w.size() >= 3 ? unsignedNumber(w[2]) : std::nullopt;
      if (!count) throw scan.badLine("bad element line '" + std::string(line) + "' (element NAME COUNT)");
      h.elements.push_back({std::string(w[1]), *count, {}});
    } else if (w[0] == "property") {
      if (h.elements.empty()) throw scan.badLine("property before any element");
      h.elements.back().properties.push_back(parseProperty(w, h.elements.back(), scan));
    }  // obj_info and unknown keywords: ignored
  }
  if (!formatSeen) throw scan.bad("the header has no format line");
  return h;
}

// ---- rows ---------------------------------------------------------------------------------

struct RowReader {
  const std::vector<char>& bytes;
  const std::function<InputError(const std::string&)>& bad;
  std::size_t pos;   // byte offset of the next value
  std::size_t line;  // ascii: the line of `pos`
  bool swap = false;

  std::string where(const Element& e, std::size_t row, const Property& p) const {
    return rowName(e, row) + ", property '" + p.name + "'";
  }

  // Refuses a row count the remaining bytes cannot hold, before its columns are allocated.
  void checkCount(const Element& e, Format format) const {
    const std::size_t left = bytes.size() - pos;
    const std::string announced = "element " + e.name + " " + std::to_string(e.count);
    if (format == Format::Ascii) {
      const std::size_t n = e.properties.size();
      if (e.count > maxAsciiValues(left) / n)
        throw bad(announced + " of " + std::to_string(n) + " properties cannot fit in the " + std::to_string(left) +
                  " bytes of ascii data (each value takes at least 2 bytes)");
      return;
    }
    std::size_t stride = 0;
    bool lists = false;
    for (const Property& p : e.properties) {
      stride += info(p.listLength.value_or(p.type)).size;
      lists = lists || p.isList();
    }
    if (e.count > left / stride)
      throw bad("binary data of " + std::to_string(left) + " bytes holds fewer than the " + std::to_string(e.count) +
                " " + rowsName(e) + " of " + (lists ? "at least " : "") + std::to_string(stride) + " bytes that '" +
                announced + "' announces");
  }

  // ---- binary
  double take(Type t, const Element& e, std::size_t row, const Property& p) {
    const std::size_t n = info(t).size;
    if (bytes.size() - pos < n)
      throw bad("binary data ends at " + where(e, row, p) + " (byte offset " + std::to_string(pos) + " of " +
                std::to_string(bytes.size()) + ")");
    const double v = decode(bytes.data() + pos, t, swap);
    pos += n;
    return v;
  }
  std::size_t binaryListLength(const Element& e, std::size_t row, const Property& p) {
    const std::size_t at = pos;
    const double n = take(*p.listLength, e, row, p);
    if (n < 0 || n > double((bytes.size() - pos) / info(p.type).size))
      throw bad("list length " + lengthText(n) + " at " + where(e, row, p) + " (byte offset " + std::to_string(at) +
                ") is " + (n < 0 ? "negative" : "more than the data left holds"));
    return static_cast<std::size_t>(n);
  }

  // ---- ascii
  std::optional<std::string_view> token() {
    while (pos < bytes.size() && isSpace(bytes[pos])) line += bytes[pos++] == '\n';
    if (pos >= bytes.size()) return std::nullopt;
    const std::size_t start = pos;
    while (pos < bytes.size() && !isSpace(bytes[pos])) ++pos;
    return std::string_view(bytes.data() + start, pos - start);
  }
  double asciiValue(Type type, const Element& e, std::size_t row, const Property& p) {
    const auto t = token();
    if (!t) throw bad("ascii data ends at " + where(e, row, p) + " (line " + std::to_string(line) + ")");
    const auto v = number(*t);
    if (!v)
      throw bad("bad number '" + std::string(*t) + "' at " + where(e, row, p) + " (line " + std::to_string(line) + ")");
    return type == Type::Float32 ? asFloat(*v) : *v;
  }
  std::size_t asciiListLength(const Element& e, std::size_t row, const Property& p) {
    const double n = asciiValue(*p.listLength, e, row, p);
    if (!(n >= 0) || n != std::floor(n) || n > double(maxAsciiValues(bytes.size() - pos)))
      throw bad("bad list length " + lengthText(n) + " at " + where(e, row, p) + " (line " + std::to_string(line) +
                ")");
    return static_cast<std::size_t>(n);
  }

  std::vector<Column> element(const Element& e, Format format) {
    std::vector<Column> cols(e.properties.size());
    if (cols.empty()) return cols;
    checkCount(e, format);
    for (std::size_t k = 0; k < cols.size(); ++k) {
      if (!e.properties[k].isList()) {
        cols[k].values.resize(e.count);
        continue;
      }
      cols[k].starts.reserve(e.count + 1);
      cols[k].starts.push_back(0);
    }
    const bool ascii = format == Format::Ascii;
    for (std::size_t r = 0; r < e.count; ++r)
      for (std::size_t k = 0; k < cols.size(); ++k) {
        const Property& p = e.properties[k];
        if (!p.isList()) {
          cols[k].values[r] = ascii ? asciiValue(p.type, e, r, p) : take(p.type, e, r, p);
          continue;
        }
        const std::size_t n = ascii ? asciiListLength(e, r, p) : binaryListLength(e, r, p);
        for (std::size_t i = 0; i < n; ++i)
          cols[k].values.push_back(ascii ? asciiValue(p.type, e, r, p) : take(p.type, e, r, p));
        cols[k].starts.push_back(cols[k].values.size());
      }
    return cols;
  }
};

// ---- writing ------------------------------------------------------------------------------

template <class T>
T clampedInteger(double v) {
  if (std::isnan(v)) return 0;
  if (v <= static_cast<double>(std::numeric_limits<T>::min())) return std::numeric_limits<T>::min();
  if (v >= static_cast<double>(std::numeric_limits<T>::max())) return std::numeric_limits<T>::max();
  return static_cast<T>(v);
}

// One value: its bytes (binary), or its shortest text that reads back the same and a space (ascii).
template <class T>
void emit(std::string& out, T v, bool text, bool swap) {
  if (!text) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof v);
    if (swap) std::reverse(b, b + sizeof v);
    out.append(b, sizeof v);
    return;
  }
  char b[64];
  const auto [end, ec] = std::to_chars(b, b + sizeof b, v);
  out.append(b, ec == std::errc() ? end : b);
  out += ' ';
}

constexpr std::size_t kFlushBytes = std::size_t{1} << 20;

}  // namespace

// ---- API ----------------------------------------------------------------------------------

std::optional<std::size_t> Element::find(std::string_view property) const {
  for (std::size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == property) return i;
  return std::nullopt;
}

const Element* Header::find(std::string_view element) const {
  for (const Element& e : elements)
    if (e.name == element) return &e;
  return nullptr;
}

const Column* Table::find(std::string_view element, std::string_view property) const {
  for (std::size_t e = 0; e < header.elements.size() && e < columns.size(); ++e) {
    if (header.elements[e].name != element) continue;
    const auto p = header.elements[e].find(property);
    return p ? &columns[e][*p] : nullptr;
  }
  return nullptr;
}

InputError Reader::error(const std::string& why) const { return InputError("PLY '" + path_.string() + "': " + why); }

Reader::Reader(const std::filesystem::path& path) : path_(path) {
  const std::function<InputError(const std::string&)> bad = [this](const std::string& why) { return error(why); };
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("cannot open '" + path.string() + "'");
    bytes_.assign(std::istreambuf_iterator<char>(in), {});
    HeaderScan scan{bytes_, bad};
    header_ = parseHeader(scan);
    dataStart_ = std::min(scan.pos, bytes_.size());  // end_header may be the last line, without a newline
    headerLines_ = scan.line;
  } catch (const std::bad_alloc&) {
    throw error("out of memory while reading it");
  } catch (const std::length_error&) {
    throw error("out of memory while reading it");
  }
}

Table Reader::read(std::size_t elements) const {
  const std::function<InputError(const std::string&)> bad = [this](const std::string& why) { return error(why); };
  try {
    Table t;
    t.header = header_;
    RowReader rows{bytes_, bad, dataStart_, headerLines_ + 1};
    rows.swap = (header_.format == Format::BinaryBigEndian) != (std::endian::native == std::endian::big);
    const std::size_t n = std::min(elements, header_.elements.size());
    for (std::size_t e = 0; e < n; ++e) t.columns.push_back(rows.element(header_.elements[e], header_.format));
    return t;
  } catch (const std::bad_alloc&) {
    throw error("out of memory while reading it");
  } catch (const std::length_error&) {
    throw error("out of memory while reading it");
  }
}

Table read(const std::filesystem::path& path) { return Reader(path).read(); }

RowWriter::RowWriter(const Header& header, std::ostream& out, std::string file)
    : header_(header), out_(out), file_(std::move(file)) {
  element_ = 0;
  while (element_ < header_.elements.size() &&
         (header_.elements[element_].count == 0 || header_.elements[element_].properties.empty()))
    ++element_;
}

const Property& RowWriter::next(bool list) {
  if (element_ >= header_.elements.size())
    throw std::logic_error("PLY '" + file_ + "': more values than the header announces");
  const Element& e = header_.elements[element_];
  const Property& p = e.properties[property_];
  if (p.isList() != list)
    throw std::logic_error("PLY '" + file_ + "': property '" + p.name + "' of element '" + e.name + "' is " +
                           (p.isList() ? "a list" : "a scalar"));
  return p;
}

void RowWriter::encode(Type type, double v) {
  const bool text = header_.format == Format::Ascii;
  const bool swap = (header_.format == Format::BinaryBigEndian) != (std::endian::native == std::endian::big);
  switch (type) {
    case Type::Int8: return emit(buffer_, clampedInteger<std::int8_t>(v), text, swap);
    case Type::UInt8: return emit(buffer_, clampedInteger<std::uint8_t>(v), text, swap);
    case Type::Int16: return emit(buffer_, clampedInteger<std::int16_t>(v), text, swap);
    case Type::UInt16: return emit(buffer_, clampedInteger<std::uint16_t>(v), text, swap);
    case Type::Int32: return emit(buffer_, clampedInteger<std::int32_t>(v), text, swap);
    case Type::UInt32: return emit(buffer_, clampedInteger<std::uint32_t>(v), text, swap);
    case Type::Float32: return emit(buffer_, static_cast<float>(v), text, swap);
    case Type::Float64: return emit(buffer_, v, text, swap);
  }
}

void RowWriter::advance() {
  const Element& e = header_.elements[element_];
  if (++property_ < e.properties.size()) return;
  property_ = 0;
  if (header_.format == Format::Ascii) buffer_.back() = '\n';
  if (buffer_.size() >= kFlushBytes) flush();
  if (++row_ < e.count) return;
  row_ = 0;
  do ++element_;
  while (element_ < header_.elements.size() &&
         (header_.elements[element_].count == 0 || header_.elements[element_].properties.empty()));
}

RowWriter& RowWriter::putValue(double value) {
  encode(next(false).type, value);
  advance();
  return *this;
}

RowWriter& RowWriter::putList(std::span<const double> items) {
  const Property& p = next(true);
  encode(*p.listLength, static_cast<double>(items.size()));
  for (double v : items) encode(p.type, v);
  advance();
  return *this;
}

void RowWriter::flush() {
  out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
}

void RowWriter::finish() {
  if (element_ < header_.elements.size()) {
    const Element& e = header_.elements[element_];
    throw std::logic_error("PLY '" + file_ + "': the rows end at " + rowName(e, row_) + " of the " +
                           std::to_string(e.count) + " that the header announces");
  }
  flush();
}

std::string headerText(const Header& header) {
  std::string h = "ply\nformat " + std::string(formatName(header.format)) + " 1.0\n";
  for (const std::string& c : header.comments) h += "comment " + c + "\n";
  for (const Element& e : header.elements) {
    h += "element " + e.name + " " + std::to_string(e.count) + "\n";
    for (const Property& p : e.properties) {
      h += "property ";
      if (p.isList()) h += "list " + std::string(info(*p.listLength).classic) + " ";
      h += std::string(info(p.type).classic) + " " + p.name + "\n";
    }
  }
  return h + "end_header\n";
}

void write(const std::filesystem::path& path, const Header& header, const std::function<void(RowWriter&)>& rows) {
  try {
    writeFileAtomically(path.string(), [&](std::ostream& out) {
      out << headerText(header);
      RowWriter w(header, out, path.string());
      rows(w);
      w.finish();
    });
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(path.string() + ".tmp", ignored);  // writeFileAtomically's temporary name
    throw;
  }
}

void write(const std::filesystem::path& path, const Table& table) {
  const auto& elements = table.header.elements;
  if (table.columns.size() != elements.size())
    throw std::logic_error("PLY '" + path.string() + "': the table has columns for " +
                           std::to_string(table.columns.size()) + " of its " + std::to_string(elements.size()) +
                           " elements");
  write(path, table.header, [&](RowWriter& w) {
    for (std::size_t e = 0; e < elements.size(); ++e)
      for (std::size_t r = 0; r < elements[e].count; ++r)
        for (std::size_t p = 0; p < elements[e].properties.size(); ++p) {
          const Column& c = table.columns[e][p];
          if (elements[e].properties[p].isList()) w.putList(c.list(r));
          else w.put(c.values[r]);
        }
  });
}

}  // namespace thermomap::ply

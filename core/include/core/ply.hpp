#pragma once
// PLY (Stanford polygon) files as tables: a header of elements (vertex, face, ...) with typed
// properties, then each element's rows. Formats ascii, binary_little_endian and
// binary_big_endian; scalar types char/int8, uchar/uint8, short/int16, ushort/uint16, int/int32,
// uint/uint32, float/float32, double/float64; list properties (a length type and an item type,
// as a face's vertex_indices).
//
// Reading keeps every value as a double (exact for every PLY type); ascii values are numbers
// separated by white space (nan and inf too), a float property's rounded to float as a binary
// file would hold it. Header lines may end in CR LF; obj_info and unknown keywords are ignored.
// The header's row counts are checked against the bytes in the file before anything of that
// size is allocated. Errors are InputError("PLY '<path>': ..."), naming the element, row and
// property, and the header line, ascii line or byte offset, where a value is bad or missing.
//
// Writing emits the header (classic type names: char uchar short ushort int uint float double),
// then the rows as the caller gives them, value by value in the header's order; the file is
// written to a temporary name and renamed (core/atomic_file.hpp).
#include <cstddef>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <iosfwd>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace thermomap::ply {

enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };
enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

struct Property {
  std::string name;
  Type type = Type::Float32;      // a scalar's type, or a list's item type
  std::optional<Type> listLength;  // a list: the type of its length (an integer type)
  bool isList() const { return listLength.has_value(); }
};

struct Element {
  std::string name;
  std::size_t count = 0;  // rows
  std::vector<Property> properties;
  // The index of the first property so called; nullopt where there is none.
  std::optional<std::size_t> find(std::string_view property) const;
};

struct Header {
  Format format = Format::BinaryLittleEndian;
  std::vector<std::string> comments;  // the text after "comment ", in order
  std::vector<Element> elements;
  const Element* find(std::string_view element) const;  // the first element so called; nullptr where none
};

// One property's values over an element's rows. A scalar has one value per row. A list's row r
// holds values[starts[r] .. starts[r + 1]); starts has count + 1 entries.
struct Column {
  std::vector<double> values;
  std::vector<std::size_t> starts;
  std::span<const double> list(std::size_t row) const {
    return {values.data() + starts[row], starts[row + 1] - starts[row]};
  }
};

struct Table {
  Header header;
  // columns[e][p]: element e's property p, for the elements read (all, or the first n).
  std::vector<std::vector<Column>> columns;
  // The column of `property` in `element`; nullptr where either is missing or was not read.
  const Column* find(std::string_view element, std::string_view property) const;
};

// A PLY file: opening it reads the file and parses its header, so a caller can check the
// header before any row is read.
class Reader {
 public:
  explicit Reader(const std::filesystem::path& path);  // InputError: cannot open, bad header
  const Header& header() const { return header_; }
  // InputError("PLY '<path>': <why>"), for callers' own checks on the header or the rows.
  InputError error(const std::string& why) const;
  // The rows of the first `elements` elements (the rest are neither parsed nor checked).
  Table read(std::size_t elements = std::numeric_limits<std::size_t>::max()) const;

 private:
  std::filesystem::path path_;
  std::vector<char> bytes_;
  Header header_;
  std::size_t dataStart_ = 0;  // byte offset just after end_header's line
  std::size_t headerLines_ = 0;
};

// Reader(path).read(): every element.
Table read(const std::filesystem::path& path);

// Takes the rows of a file being written, value by value, in the header's order: for each
// element, for each row, each property (put for a scalar, putList for a list). A value is
// converted to its property's type (integers rounded toward zero and clamped to the type's
// range, NaN as 0). Giving a value the header has no room for, or a list for a scalar (or the
// reverse), throws std::logic_error.
class RowWriter {
 public:
  template <class T>
    requires std::is_arithmetic_v<T>
  RowWriter& put(T value) {
    return putValue(static_cast<double>(value));
  }
  RowWriter& putList(std::span<const double> items);
  RowWriter& putList(std::initializer_list<double> items) { return putList(std::span(items.begin(), items.size())); }

 private:
  friend void write(const std::filesystem::path&, const Header&, const std::function<void(RowWriter&)>&);
  RowWriter(const Header& header, std::ostream& out, std::string file);
  RowWriter& putValue(double value);
  const Property& next(bool list);
  void encode(Type type, double value);
  void advance();
  void flush();
  void finish();

  const Header& header_;
  std::ostream& out_;
  std::string file_;
  std::string buffer_;
  std::size_t element_ = 0, row_ = 0, property_ = 0;
};

// The header as written: "ply", "format ... 1.0", the comments, the elements and properties,
// "end_header", each line ending in '\n'.
std::string headerText(const Header& header);

// Writes header then the rows that `rows` gives; std::logic_error when it gives fewer values
// than the header announces. InputError when the file cannot be written.
void write(const std::filesystem::path& path, const Header& header, const std::function<void(RowWriter&)>& rows);
// A table as read back: every element of its header, its columns' values.
void write(const std::filesystem::path& path, const Table& table);

}  // namespace thermomap::ply

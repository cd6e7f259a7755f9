// PLY tables: round trips of every format with list properties, the exact header text, and bad
// files as errors naming the file and the place (truncated data, counts larger than the file,
// unknown types, bad numbers).
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/ply.hpp"
#include "support/scratch.hpp"

namespace thermomap {
namespace {

std::filesystem::path scratch(const std::string& name) { return test::scratchFile("ply", name); }

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The message of the InputError that f throws ("" and a failure where it throws none).
std::string inputError(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

void expectMentions(const std::string& message, const std::vector<std::string>& parts) {
  for (const std::string& p : parts) EXPECT_NE(message.find(p), std::string::npos) << "'" << p << "' in: " << message;
}

// A vertex element of every scalar type and a face element with a list, three vertices, two faces.
ply::Header sampleHeader(ply::Format format) {
  using ply::Type;
  ply::Header h;
  h.format = format;
  h.comments = {"a test table", "second comment"};
  h.elements.push_back({"vertex",
                        3,
                        {{"x", Type::Float32, {}},
                         {"y", Type::Float64, {}},
                         {"c", Type::Int8, {}},
                         {"red", Type::UInt8, {}},
                         {"s", Type::Int16, {}},
                         {"u", Type::UInt16, {}},
                         {"i", Type::Int32, {}},
                         {"n", Type::UInt32, {}}}});
  h.elements.push_back({"face", 2, {{"vertex_indices", Type::Int32, Type::UInt8}, {"flag", Type::UInt8, {}}}});
  return h;
}

const double kNan = std::numeric_limits<double>::quiet_NaN();
const std::vector<std::vector<double>> kVertices = {
    {0.5, -1.0 / 3.0, -128, 255, -32768, 65535, -2147483647, 4294967295.0},
    {-2.25, kNan, 127, 0, 12, 7, 42, 0},
    {1e-7, 1e300, 0, 17, -1, 1, 0, 1}};
const std::vector<std::vector<double>> kFaces = {{0, 1, 2}, {2, 1, 0, 1}};

void writeSample(const std::filesystem::path& path, ply::Format format) {
  ply::write(path, sampleHeader(format), [](ply::RowWriter& w) {
    for (const auto& v : kVertices)
      for (double x : v) w.put(x);
    for (std::size_t f = 0; f < kFaces.size(); ++f) w.putList(kFaces[f]).put(double(f));
  });
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void expectSample(const ply::Table& t, ply::Format format) {
  EXPECT_EQ(t.header.format, format);
  EXPECT_EQ(t.header.comments, (std::vector<std::string>{"a test table", "second comment"}));
  ASSERT_EQ(t.header.elements.size(), 2u);
  ASSERT_EQ(t.columns.size(), 2u);
  const ply::Element& v = t.header.elements[0];
  EXPECT_EQ(v.name, "vertex");
  ASSERT_EQ(v.count, 3u);
  ASSERT_EQ(v.properties.size(), 8u);
  EXPECT_EQ(v.properties[3].type, ply::Type::UInt8);
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t p = 0; p < 8; ++p) {
      // x is float32: the value as a float holds it.
      const double want = p == 0 ? double(float(kVertices[r][p])) : kVertices[r][p];
      EXPECT_TRUE(same(t.columns[0][p].values[r], want))
          << "row " << r << " property " << v.properties[p].name << ": " << t.columns[0][p].values[r] << " vs " << want;
    }
  const ply::Column* faces = t.find("face", "vertex_indices");
  ASSERT_NE(faces, nullptr);
  EXPECT_TRUE(t.header.elements[1].properties[0].isList());
  EXPECT_EQ(t.header.elements[1].properties[0].listLength, ply::Type::UInt8);
  for (std::size_t f = 0; f < kFaces.size(); ++f) {
    const auto l = faces->list(f);
    EXPECT_EQ(std::vector<double>(l.begin(), l.end()), kFaces[f]);
  }
  EXPECT_EQ(t.find("face", "flag")->values, (std::vector<double>{0, 1}));
  EXPECT_EQ(t.find("face", "none"), nullptr);
  EXPECT_EQ(t.find("edge", "x"), nullptr);
}

TEST(Ply, EveryFormatRoundTripsWithListProperties) {
  for (const ply::Format format : {ply::Format::Ascii, ply::Format::BinaryLittleEndian, ply::Format::BinaryBigEndian}) {
    const auto path = scratch("sample.ply");
    writeSample(path, format);
    const ply::Table t = ply::read(path);
    expectSample(t, format);
    // The table written again is the same file, byte for byte.
    const auto again = scratch("again.ply");
    ply::write(again, t);
    EXPECT_EQ(slurp(again), slurp(path));
    EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  }
}

TEST(Ply, HeaderTextAndBinaryLayoutAreExact) {
  const auto path = scratch("layout.ply");
  writeSample(path, ply::Format::BinaryLittleEndian);
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment a test table\ncomment second comment\nelement vertex 3\n"
      "property float x\nproperty double y\nproperty char c\nproperty uchar red\nproperty short s\n"
      "property ushort u\nproperty int i\nproperty uint n\nelement face 2\n"
      "property list uchar int vertex_indices\nproperty uchar flag\nend_header\n";
  EXPECT_EQ(ply::headerText(sampleHeader(ply::Format::BinaryLittleEndian)), header);
  const std::string file = slurp(path);
  ASSERT_EQ(file.substr(0, header.size()), header);
  // vertices: 4 + 8 + 1 + 1 + 2 + 2 + 4 + 4 bytes; faces: 1 + 4n + 1
  EXPECT_EQ(file.size(), header.size() + 3 * 26 + (1 + 12 + 1) + (1 + 16 + 1));
  float x0 = 0;
  std::memcpy(&x0, file.data() + header.size(), 4);
  EXPECT_EQ(x0, 0.5f);
  EXPECT_EQ(std::uint8_t(file[header.size() + 13]), 255);  // red of vertex 0
}

TEST(Ply, ReadsTheSizedTypeNamesAndCrLfHeadersAndMayStopAfterTheFirstElements) {
  const auto path = scratch("sized.ply");
  writeText(path,
            "ply\r\nformat ascii 1.0\r\ncomment  two spaces\r\nobj_info ignored\r\nelement vertex 2\r\n"
            "property float32 x\r\nproperty uint8 g\r\nelement face 1\r\nproperty list uint8 int32 vertex_indices\r\n"
            "end_header\r\n+1.5 200\r\n-nan 3\r\n3 0 1 not-a-number\r\n");
  ply::Reader reader(path);
  EXPECT_EQ(reader.header().comments, std::vector<std::string>{" two spaces"});
  const ply::Table t = reader.read(1);  // the bad face is not parsed
  ASSERT_EQ(t.columns.size(), 1u);
  EXPECT_EQ(t.columns[0][0].values[0], 1.5);
  EXPECT_TRUE(std::isnan(t.columns[0][0].values[1]));
  EXPECT_EQ(t.columns[0][1].values, (std::vector<double>{200, 3}));
  EXPECT_EQ(t.find("face", "vertex_indices"), nullptr);
  expectMentions(inputError([&] { reader.read(); }),
                 {path.string(), "bad number 'not-a-number'", "'face' row 0", "'vertex_indices'", "line 13"});
}

TEST(Ply, TruncatedFilesAreErrorsNamingTheFileAndThePlace) {
  for (const ply::Format format : {ply::Format::BinaryLittleEndian, ply::Format::Ascii}) {
    const auto path = scratch("full.ply");
    writeSample(path, format);
    const std::string full = slurp(path);
    const auto cut = scratch("cut.ply");
    // Cut the last face's flag: the vertices and the lists are whole.
    writeText(cut, full.substr(0, full.size() - (format == ply::Format::Ascii ? 2 : 1)));
    const std::string place = format == ply::Format::Ascii
                                  ? "ascii data ends at 'face' row 1, property 'flag' (line"
                                  : "binary data ends at 'face' row 1, property 'flag' (byte offset";
    expectMentions(inputError([&] { ply::read(cut); }), {"PLY '" + cut.string() + "'", place});
    // Cut inside the header.
    writeText(cut, full.substr(0, 40));
    expectMentions(inputError([&] { ply::read(cut); }), {cut.string(), "header ends before end_header"});
  }
}

// Peak resident memory of this process so far, in MiB (Linux: ru_maxrss is in KiB).
double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

TEST(Ply, CountsLargerThanTheFileAreRefusedBeforeAllocating) {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  struct Case {
    std::string name, text;
    std::vector<std::string> mentions;
  };
  std::vector<Case> cases;
  for (const std::string n : {"4000000000", "400000000"}) {
    cases.push_back({"binary.ply",
                     "ply\nformat binary_little_endian 1.0\nelement vertex " + n + "\n" + xyz + "end_header\n" +
                         std::string(24, '\0'),
                     {"binary data of 24 bytes holds fewer than the " + n + " vertices of 12 bytes",
                      "'element vertex " + n + "'"}});
    cases.push_back(
        {"big.ply",
         "ply\nformat binary_big_endian 1.0\nelement vertex 1\n" + xyz + "element face " + n +
             "\nproperty list uchar int vertex_indices\nend_header\n" + std::string(12 + 30, '\0'),
         {"30 bytes holds fewer than the " + n + " 'face' rows of at least 1 bytes", "'element face " + n + "'"}});
    cases.push_back({"ascii.ply",
                     "ply\nformat ascii 1.0\nelement vertex " + n + "\n" + xyz + "end_header\n1 2 3\n4 5 6\n",
                     {"element vertex " + n + " of 3 properties cannot fit in the 12 bytes of ascii data"}});
  }
  // A list length larger than the data left is refused before its items are read.
  cases.push_back({"list.ply",
                   "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uint int vertex_indices\n"
                   "end_header\n\xff\xff\xff\x0f" +
                       std::string(8, '\0'),
                   {"list length 268435455 at 'face' row 0, property 'vertex_indices' (byte offset",
                    "more than the data left holds"}});
  for (const Case& c : cases) {
    const auto path = scratch(c.name);
    writeText(path, c.text);
    const double before = peakRssMiB();
    auto mentions = c.mentions;
    mentions.push_back("PLY '" + path.string() + "'");
    expectMentions(inputError([&] { ply::read(path); }), mentions);
    EXPECT_LT(peakRssMiB() - before, 200.0) << c.name << ": peak memory grew";
  }
}

TEST(Ply, BadHeadersAreErrorsNamingTheLine) {
  const auto path = scratch("bad.ply");
  const auto header = [&](const std::string& body) {
    writeText(path, "ply\nformat ascii 1.0\n" + body + "end_header\n");
    return inputError([&] { ply::Reader r(path); });
  };
  expectMentions(header("element vertex 1\nproperty int64 x\n"),
                 {path.string(), "header line 4", "unknown property type 'int64'", "property 'x'", "element 'vertex'"});
  expectMentions(header("element face 1\nproperty list uchar quad vertex_indices\n"),
                 {"header line 4", "unknown property type 'quad'", "'vertex_indices'"});
  expectMentions(header("element face 1\nproperty list float int vertex_indices\n"),
                 {"list length type 'float'", "not an integer type"});
  expectMentions(header("property float x\n"), {"header line 3", "property before any element"});
  expectMentions(header("element vertex -1\n"), {"header line 3", "bad element line"});
  expectMentions(header("element vertex 1\nproperty float\n"), {"header line 4", "bad property line"});
  writeText(path, "ply\nformat binary_middle_endian 1.0\nend_header\n");
  expectMentions(inputError([&] { ply::Reader r(path); }), {"header line 2", "unknown format 'binary_middle_endian'"});
  writeText(path, "ply\nelement vertex 0\nend_header\n");
  expectMentions(inputError([&] { ply::Reader r(path); }), {"no format line"});
  writeText(path, "PLY\n");
  expectMentions(inputError([&] { ply::Reader r(path); }), {path.string(), "no 'ply' magic"});
  expectMentions(inputError([&] { ply::Reader r(scratch("missing.ply")); }), {"cannot open", "missing.ply"});
}

TEST(Ply, AWriterGivenTheWrongValuesThrowsAndLeavesNoFile) {
  const auto path = scratch("wrong.ply");
  const ply::Header h = sampleHeader(ply::Format::BinaryLittleEndian);
  EXPECT_THROW(ply::write(path, h, [](ply::RowWriter& w) { w.put(1); }), std::logic_error);           // too few
  EXPECT_THROW(ply::write(path, h, [](ply::RowWriter& w) { w.putList({1, 2}); }), std::logic_error);  // a list for x
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  // Integers are clamped to their type, NaN written as 0.
  ply::Header one;
  one.elements.push_back(
      {"vertex", 1, {{"a", ply::Type::UInt8, {}}, {"b", ply::Type::Int16, {}}, {"c", ply::Type::UInt32, {}}}});
  ply::write(path, one, [](ply::RowWriter& w) { w.put(300).put(-1e9).put(kNan); });
  const ply::Table t = ply::read(path);
  EXPECT_EQ(t.columns[0][0].values[0], 255);
  EXPECT_EQ(t.columns[0][1].values[0], -32768);
  EXPECT_EQ(t.columns[0][2].values[0], 0);
}

}  // namespace
}  // namespace thermomap

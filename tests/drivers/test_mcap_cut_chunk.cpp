// An MCAP file cut inside its last chunk (a recorder killed while writing it): the chunk's
// messages whose records are whole in what its bytes present decompress to come back, for
// chunks stored without compression, with zstd and with LZ4 frames. The expectation is worked
// out apart from the reader: the messages' record ends in the chunk's records, and the cut bytes
// decoded by the compression libraries called directly (tests/drivers/mcap_cut_prefix.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "drivers/compression.hpp"
#include "bag/container.hpp"
#include "bag/mcap_reader.hpp"
#include "core/error.hpp"
#include "drivers/mcap_cut_prefix.hpp"
#include "drivers/mcap_test_builder.hpp"

namespace thermomap::drivers {
namespace {

using test::mcap::Builder;
using test::mcap::Bytes;

struct Sent {
  std::uint32_t sequence;
  std::uint64_t logTime;
  Bytes data;
  std::size_t end = 0;  // of its record in the records of its chunk
};

// One chunk's framed records: optionally a Channel first, then its messages.
Bytes chunkRecords(std::vector<Sent>& messages, std::uint16_t firstChannel, bool withChannel2) {
  Bytes r;
  if (withChannel2) test::mcap::frame(r, 0x04, test::mcap::channelBody(2, 1, "/cam").b);
  for (std::size_t i = 0; i < messages.size(); ++i) {
    Sent& m = messages[i];
    const std::uint16_t channel = static_cast<std::uint16_t>(withChannel2 && i % 2 ? 2 : firstChannel);
    test::mcap::frame(r, 0x05, test::mcap::messageBody(channel, m.sequence, m.logTime, m.logTime, m.data).b);
    m.end = r.size();
  }
  return r;
}

Bytes stored(const std::string& compression, const Bytes& records) {
  if (compression == "zstd") return drivers::zstdCompress(records.data(), records.size());
  if (compression == "lz4") return drivers::lz4FrameCompress(records.data(), records.size());
  return records;
}

// A file never closed: Schema and Channel 1, a small whole chunk, then a large chunk (about
// 480 KB of records, several zstd and LZ4 blocks) that defines Channel 2 inside it. Log times
// are a shuffle over both chunks, so the merge and the order inside the cut chunk both count.
struct CutFile {
  Bytes file;
  std::vector<Sent> first, last;
  Bytes lastRecords, lastStored;
  std::size_t lastOffset = 0, lastRecordsOffset = 0;
};

CutFile makeFile(const std::string& compression, std::uint64_t declaredSize = UINT64_MAX) {
  CutFile f;
  std::mt19937 rng(7);
  std::vector<std::uint64_t> times(620);
  std::iota(times.begin(), times.end(), 1000);
  std::shuffle(times.begin(), times.end(), rng);
  for (std::uint32_t i = 0; i < times.size(); ++i) {
    // Runs of 1 to 12 equal bytes: zstd and LZ4 both compress it, to about half.
    Bytes data(50 + rng() % 1450);
    for (std::size_t k = 0; k < data.size();) {
      const std::size_t run = std::min<std::size_t>(data.size() - k, 1 + rng() % 12);
      std::fill_n(data.begin() + static_cast<long>(k), run, static_cast<std::uint8_t>(rng()));
      k += run;
    }
    (i < 20 ? f.first : f.last).push_back({i, times[i], std::move(data)});
  }
  Builder b;
  b.schema(1, "sensor_msgs/msg/Image");
  b.channel(1, 1, "/imu");
  const Bytes firstRecords = chunkRecords(f.first, 1, false);
  const Bytes firstStored = stored(compression, firstRecords);
  b.chunk(firstRecords, 0, 0, compression, &firstStored);
  f.lastRecords = chunkRecords(f.last, 1, true);
  f.lastStored = stored(compression, f.lastRecords);
  f.lastOffset = b.chunk(f.lastRecords, 0, 0, compression, &f.lastStored, declaredSize);
  f.lastRecordsOffset = b.b.size() - f.lastStored.size();
  f.file = std::move(b.b);
  return f;
}

struct Played {
  std::uint32_t sequence;
  Bytes data;
  bool operator==(const Played&) const = default;
};

std::vector<Played> play(bag::Container& c) {
  std::vector<Played> out;
  const auto cursor = c.messages({});
  bag::Message m;
  while (cursor->next(m)) out.push_back({m.sequence, Bytes(m.data, m.data + m.size)});
  return out;
}

// The messages whole in what the cut chunk's bytes before `cut` decode to (at most `declared`
// bytes), and the first chunk's, in log-time order.
std::vector<Played> expected(const CutFile& f, const std::string& compression, std::size_t cut,
                             std::size_t declared) {
  std::vector<const Sent*> whole;
  for (const Sent& m : f.first) whole.push_back(&m);
  if (cut >= f.lastRecordsOffset) {
    const Bytes prefix = test::mcap::decodedPrefix(compression, f.lastStored.data(), cut - f.lastRecordsOffset,
                                                   std::min(declared, f.lastRecords.size()));
    // The premise: the libraries decode a cut stream to a prefix of the records.
    EXPECT_TRUE(std::equal(prefix.begin(), prefix.end(), f.lastRecords.begin()));
    const std::vector<std::size_t> ends = test::mcap::wholeRecordEnds(prefix);
    for (const Sent& m : f.last)
      if (!ends.empty() && m.end <= ends.back()) whole.push_back(&m);
  }
  std::sort(whole.begin(), whole.end(), [](const Sent* a, const Sent* b) { return a->logTime < b->logTime; });
  std::vector<Played> out;
  for (const Sent* m : whole) out.push_back({m->sequence, m->data});
  return out;
}

// Returns how many of the cut chunk's messages came back.
std::size_t checkCut(const CutFile& f, const std::string& compression, std::size_t cut,
                     std::size_t declared = SIZE_MAX) {
  SCOPED_TRACE(compression + " chunk, cut at byte " + std::to_string(cut) + " of " + std::to_string(f.file.size()));
  const auto c = bag::openMcap(bag::mcap::memorySource(Bytes(f.file.begin(), f.file.begin() + static_cast<long>(cut)),
                                                       "cut.mcap"));
  const std::vector<Played> want = expected(f, compression, cut, declared);
  EXPECT_EQ(play(*c), want);
  const BagSalvage s = c->salvage();
  EXPECT_TRUE(s.salvaged);
  EXPECT_EQ(s.file, "cut.mcap");
  EXPECT_EQ(s.dataEnd, cut == f.file.size() ? cut : f.lastOffset);  // the cut chunk lies past it
  EXPECT_EQ(s.lostBytes, cut - s.dataEnd);
  EXPECT_EQ(s.recoveredMessages, want.size());
  std::uint64_t listed = 0;
  for (const BagTopic& t : c->topics()) listed += t.count;
  EXPECT_EQ(listed, want.size());
  return want.size() - f.first.size();
}

class McapCutChunk : public ::testing::TestWithParam<const char*> {};

TEST_P(McapCutChunk, YieldsTheMessagesWholeInItsRecoverablePrefix) {
  const std::string compression = GetParam();
  const CutFile f = makeFile(compression);
  std::vector<std::size_t> cuts;
  for (std::size_t at = f.lastOffset; at <= f.lastRecordsOffset + 2; ++at) cuts.push_back(at);  // in its fields
  std::mt19937 rng(5);
  for (int k = 0; k < 250; ++k) cuts.push_back(f.lastRecordsOffset + rng() % f.lastStored.size());
  cuts.push_back(f.file.size() - 1);
  cuts.push_back(f.file.size());  // whole again: every message, its CRC checked
  std::size_t partial = 0;
  for (const std::size_t cut : cuts) {
    const std::size_t got = checkCut(f, compression, cut);
    partial += got > 0 && got < f.last.size();
  }
  EXPECT_GT(partial, 150u);  // all but the cuts in its first block recover part of the chunk
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapCutChunk, ::testing::Values("", "zstd", "lz4"),
                         [](const auto& p) { return std::string(*p.param ? p.param : "none"); });

TEST(McapCutChunkBounds, ItsDeclaredUncompressedSizeBoundsThePrefix) {
  const std::size_t declared = 200000;
  const CutFile f = makeFile("zstd", declared);
  std::size_t partial = 0, most = 0;
  for (std::size_t cut = f.lastRecordsOffset + 1000; cut < f.file.size(); cut += 4999) {
    const std::size_t got = checkCut(f, "zstd", cut, declared);
    partial += got > 0;
    most = std::max(most, got);
  }
  EXPECT_GT(partial, 20u);
  EXPECT_LT(most, f.last.size() / 2);  // the cuts near its end stop at the declared size
}

TEST(McapCutChunkBounds, ZeroOpcodeEndsItsRecords) {
  CutFile f = makeFile("");
  const std::size_t at = f.lastRecordsOffset + f.last[100].end;
  std::fill(f.file.begin() + static_cast<long>(at), f.file.end(), 0);  // space reserved, never written
  const auto c = bag::openMcap(bag::mcap::memorySource(Bytes(f.file.begin(), f.file.end() - 10), "z.mcap"));
  EXPECT_EQ(c->salvage().recoveredMessages, f.first.size() + 101);
  EXPECT_EQ(play(*c).size(), f.first.size() + 101);
}

TEST(McapCutChunkBounds, AChunkWithUnknownCompressionCutShortIsLostQuietly) {
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  b.message(1, 0, 5, Bytes(3, 1));
  Bytes records;
  test::mcap::frame(records, 0x05, test::mcap::messageBody(1, 1, 6, 6, Bytes(100, 2)).b);
  const std::size_t at = b.chunk(records, 6, 6, "brotli");
  const auto c = bag::openMcap(bag::mcap::memorySource(Bytes(b.b.begin(), b.b.end() - 20), "u.mcap"));
  EXPECT_EQ(play(*c).size(), 1u);
  EXPECT_EQ(c->salvage().dataEnd, at);
  // A compression name of 4 GiB, in a record whose declared length would hold it.
  Bytes huge(b.b.begin(), b.b.begin() + static_cast<long>(at) + 9 + 28);
  const Bytes name = test::mcap::Fields().put(std::uint32_t{0xFFFFFFFF}).put(std::uint64_t{0}).b;
  huge.insert(huge.end(), name.begin(), name.end());  // its length and 8 bytes of it
  huge[at + 1 + 7] = 0x01;  // length 2^56 and more
  const auto h = bag::openMcap(bag::mcap::memorySource(huge, "u.mcap"));
  EXPECT_EQ(play(*h).size(), 1u);
  EXPECT_EQ(h->salvage().dataEnd, at);
}

// Flips a bit of the uncompressed_crc of the Chunk record at `at`.
void breakCrc(Bytes& file, std::size_t at) { file[at + 9 + 24] ^= 0x01; }

std::string playError(const Bytes& file) {
  try {
    const auto c = bag::openMcap(bag::mcap::memorySource(file, "crc.mcap"));
    play(*c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(McapCutChunkCrc, AWholeChunkWithAWrongCrcIsStillAnError) {
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  Bytes records;
  for (std::uint32_t i = 0; i < 10; ++i)
    test::mcap::frame(records, 0x05, test::mcap::messageBody(1, i, i, i, Bytes(40, 3)).b);
  const std::size_t at = b.chunk(records, 0, 9);
  breakCrc(b.b, at);
  const std::string crc = "crc.mcap: Chunk record at byte " + std::to_string(at) + ": CRC mismatch";
  Builder followed = b;  // not closed, another record after the chunk
  followed.metadata("m");
  Builder closed = b;
  closed.finish();
  for (const Bytes* whole : {&b.b, &followed.b, &closed.b}) {
    const std::string e = playError(*whole);
    EXPECT_NE(e.find(crc), std::string::npos) << e;
  }
  // Cut inside it: its CRC is of records no longer all there, so not checked.
  const auto c = bag::openMcap(bag::mcap::memorySource(Bytes(b.b.begin(), b.b.end() - 1), "crc.mcap"));
  const std::vector<Played> got = play(*c);
  ASSERT_EQ(got.size(), 9u);
  EXPECT_EQ(got.back().sequence, 8u);
  EXPECT_EQ(c->salvage().recoveredMessages, 9u);
}

}  // namespace
}  // namespace thermomap::drivers

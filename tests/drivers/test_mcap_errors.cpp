// MCAP input the reader must refuse with one clear error naming the record and its byte
// offset (a wrong CRC, a length past the end, an absurd size, a string past its record), and
// input it must read although it is unusual (padding, unknown opcodes, attachments, metadata,
// channels defined only inside chunks, lz4 chunks, encodings other than cdr).
#include <gtest/gtest.h>

#include <fstream>

#include "drivers/compression.hpp"
#include "bag/container.hpp"
#include "bag/mcap_reader.hpp"
#include "bag/mcap_writer.hpp"
#include "core/error.hpp"
#include "drivers/mcap_test_builder.hpp"
#include "support/scratch.hpp"

namespace thermomap::drivers {
namespace {

using test::mcap::Builder;
using test::mcap::Bytes;
using test::mcap::Record;

std::unique_ptr<bag::Container> openBytes(const Bytes& b) {
  return bag::openMcap(bag::mcap::memorySource(b, "x.mcap"));
}

std::size_t countMessages(bag::Container& c, const std::set<std::string>& topics = {}) {
  const auto cursor = c.messages(topics);
  bag::Message m;
  std::size_t n = 0;
  while (cursor->next(m)) ++n;
  return n;
}

// The InputError that opening and reading everything throws ("" when none).
std::string errorOf(const Bytes& b) {
  try {
    const auto c = openBytes(b);
    c->topics();
    countMessages(*c);
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

Bytes writtenFile() {
  const std::string path = test::scratchFile("mcap_errors", "written.mcap").string();
  {
    const auto writer = bag::createMcapWriter(path, bag::McapWriterOptions{500});
    const std::uint16_t c = writer->addChannel("/imu", "sensor_msgs/msg/Imu", "float64 x\n");
    const Bytes data(100, 3);
    for (std::uint32_t i = 0; i < 20; ++i) writer->write(c, i, i, i, data.data(), data.size());
    writer->close();
  }
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

Record first(const std::vector<Record>& records, std::uint8_t op);

// The DataEnd CRC made right again after a change, so that the change itself is what fails.
void refreshDataCrc(Bytes& f) {
  const Record end = first(test::mcap::walk(f), 0x0F);
  const std::uint32_t crc = test::mcap::crc(f, 0, end.offset);
  for (int i = 0; i < 4; ++i)
    f[end.offset + 9 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
}

Record first(const std::vector<Record>& records, std::uint8_t op) {
  return *std::find_if(records.begin(), records.end(), [&](const Record& r) { return r.op == op; });
}

#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

TEST(McapErrors, WrongChunkCrcNamesTheChunk) {
  Bytes f = writtenFile();
  const Record chunk = first(test::mcap::walk(f), 0x06);
  f[chunk.offset + 9 + 24] ^= 0x01;  // uncompressed_crc
  refreshDataCrc(f);
  const std::string e = errorOf(f);
  EXPECT_CONTAINS(e, "x.mcap: Chunk record at byte " + std::to_string(chunk.offset));
  EXPECT_CONTAINS(e, "CRC mismatch");
}

TEST(McapErrors, WrongDataSectionCrcNamesDataEnd) {
  Bytes f = writtenFile();
  const Record end = first(test::mcap::walk(f), 0x0F);
  f[end.offset + 9] ^= 0x10;
  const std::string e = errorOf(f);
  EXPECT_CONTAINS(e, "DataEnd record at byte " + std::to_string(end.offset));
  EXPECT_CONTAINS(e, "data section CRC mismatch");
}

TEST(McapErrors, ChangedDataFailsTheDataSectionCrc) {
  Bytes f = writtenFile();
  const Record chunk = first(test::mcap::walk(f), 0x06);
  f[chunk.offset + 9 + 3] ^= 0x01;  // message_start_time: only the data section CRC sees it
  EXPECT_CONTAINS(errorOf(f), "data section CRC mismatch");
}

TEST(McapErrors, WrongSummaryCrcNamesTheFooter) {
  Bytes f = writtenFile();
  const Record footer = test::mcap::walk(f).back();
  f[footer.offset + 9 + 16] ^= 0x01;
  const std::string e = errorOf(f);
  EXPECT_CONTAINS(e, "Footer record at byte " + std::to_string(footer.offset));
  EXPECT_CONTAINS(e, "summary CRC mismatch");
}

TEST(McapErrors, WrongAttachmentCrcNamesTheAttachment) {
  Builder b;
  const std::size_t at = b.attachment("calibration.yaml", Bytes(40, 9), false);
  b.finish();
  const std::string e = errorOf(b.b);
  EXPECT_CONTAINS(e, "Attachment record at byte " + std::to_string(at));
  EXPECT_CONTAINS(e, "CRC mismatch");
}

TEST(McapErrors, LengthPastTheEndOfAClosedFile) {
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  const std::size_t at = b.message(1, 0, 5, Bytes(3, 1));
  b.finish(false);
  b.b[at + 1 + 5] = 0x40;  // length ~ 2^46: past the Footer (the file ends in Footer and magic)
  const std::string e = errorOf(b.b);
  EXPECT_CONTAINS(e, "x.mcap: Message record at byte " + std::to_string(at));
  EXPECT_CONTAINS(e, "runs past the Footer");
}

TEST(McapErrors, LengthPastTheEndOfAnOpenFileIsWhereItWasCut) {
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  b.message(1, 0, 5, Bytes(3, 1));
  const std::size_t at = b.message(1, 1, 6, Bytes(3, 1));
  b.b[at + 1 + 5] = 0x40;
  const auto c = openBytes(b.b);
  EXPECT_EQ(countMessages(*c), 1u);
  EXPECT_EQ(c->salvage().dataEnd, at);
}

TEST(McapErrors, AbsurdUncompressedSizeIsRefusedBeforeAnyAllocation) {
  Bytes records;
  test::mcap::frame(records, 0x05, test::mcap::messageBody(1, 0, 1, 1, Bytes(8, 0)).b);
  const Bytes stored = drivers::zstdCompress(records.data(), records.size());
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  const std::size_t at = b.chunk(records, 1, 1, "zstd", &stored, std::uint64_t{1} << 40);
  b.finish();
  const std::string e = errorOf(b.b);
  EXPECT_CONTAINS(e, "Chunk record at byte " + std::to_string(at));
  EXPECT_CONTAINS(e, "uncompressed_size 1099511627776 is more than");
}

TEST(McapErrors, UncompressedSizeLargerThanTheDataDecompressesTo) {
  Bytes records;
  test::mcap::frame(records, 0x05, test::mcap::messageBody(1, 0, 1, 1, Bytes(8, 0)).b);
  const Bytes stored = drivers::lz4FrameCompress(records.data(), records.size());
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  const std::size_t at = b.chunk(records, 1, 1, "lz4", &stored, records.size() + 10);
  b.finish();
  const std::string e = errorOf(b.b);
  EXPECT_CONTAINS(e, "Chunk record at byte " + std::to_string(at));
  EXPECT_CONTAINS(e, "decompressed to");
}

TEST(McapErrors, StringLengthPastItsRecord) {
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  const std::size_t at = b.channel(1, 1, "/imu");
  b.b[at + 9 + 4] = 0xF0;  // the topic's length byte
  b.b[at + 9 + 7] = 0x7F;
  b.finish();
  const std::string e = errorOf(b.b);
  EXPECT_CONTAINS(e, "x.mcap: Channel record at byte " + std::to_string(at));
  EXPECT_CONTAINS(e, "field topic");
}

TEST(McapErrors, RecordPastTheEndOfItsChunk) {
  Bytes records;
  test::mcap::frame(records, 0x05, test::mcap::messageBody(1, 0, 1, 1, Bytes(8, 0)).b);
  records[1] = 200;  // the message's length, past the chunk's records
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  const std::size_t at = b.chunk(records, 1, 1);
  b.finish();
  const std::string e = errorOf(b.b);
  EXPECT_CONTAINS(e, "of the records of the Chunk record at byte " + std::to_string(at));
  EXPECT_CONTAINS(e, "runs past the chunk's");
}

TEST(McapErrors, MessageOfAChannelNeverDefined) {
  Builder b;
  const std::size_t at = b.message(4, 0, 5, Bytes(3, 1));
  b.finish();
  const std::string e = errorOf(b.b);
  EXPECT_CONTAINS(e, "Message record at byte " + std::to_string(at));
  EXPECT_CONTAINS(e, "channel_id 4 has no Channel record");
}

TEST(McapErrors, NotAnMcapFile) { EXPECT_CONTAINS(errorOf(Bytes{'#', 'R', 'O', 'S'}), "x.mcap: not an MCAP file"); }

TEST(McapReading, SkipsPaddingUnknownOpcodesAttachmentsAndMetadata) {
  Builder b;
  b.pad = 5;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  b.record(0x80, Bytes(17, 0x42));  // a private record
  b.attachment("notes.txt", Bytes(30, 'n'));
  b.metadata("rig");
  b.message(1, 7, 20, Bytes{1, 2, 3});
  b.record(0x4A, Bytes(3, 0));  // an opcode from a later version of the specification
  b.message(1, 8, 10, Bytes{4});
  b.finish();
  const auto c = openBytes(b.b);
  const auto cursor = c->messages({});
  bag::Message m;
  ASSERT_TRUE(cursor->next(m));
  EXPECT_EQ(m.sequence, 8u);
  EXPECT_EQ(m.logTime, 10);
  EXPECT_EQ(m.publishTime, 11);
  EXPECT_EQ(Bytes(m.data, m.data + m.size), Bytes{4});
  ASSERT_TRUE(cursor->next(m));
  EXPECT_EQ(m.sequence, 7u);
  EXPECT_EQ(m.channel->topic, "/imu");
  EXPECT_EQ(m.channel->type, "sensor_msgs/msg/Imu");
  EXPECT_EQ(m.channel->encoding, MessageEncoding::cdr);
  EXPECT_FALSE(cursor->next(m));
  EXPECT_FALSE(c->salvage().salvaged);
}

// Chunk B holds the earliest messages but comes second in the file; its channel is defined
// only in chunk A, and there is no summary: the reader must find the definition and merge.
TEST(McapReading, OverlappingChunksWithChannelsDefinedInsideChunks) {
  Bytes a, bRecords;
  test::mcap::frame(a, 0x03, test::mcap::schemaBody(1, "sensor_msgs/msg/Imu").b);
  test::mcap::frame(a, 0x04, test::mcap::channelBody(1, 1, "/imu").b);
  test::mcap::frame(a, 0x05, test::mcap::messageBody(1, 0, 100, 100, Bytes{0}).b);
  test::mcap::frame(a, 0x05, test::mcap::messageBody(1, 1, 300, 300, Bytes{1}).b);
  test::mcap::frame(bRecords, 0x05, test::mcap::messageBody(1, 2, 200, 200, Bytes{2}).b);
  test::mcap::frame(bRecords, 0x05, test::mcap::messageBody(1, 3, 50, 50, Bytes{3}).b);
  test::mcap::frame(bRecords, 0x05, test::mcap::messageBody(1, 4, 300, 300, Bytes{4}).b);
  const Bytes lz4 = drivers::lz4FrameCompress(a.data(), a.size());
  Builder b;
  b.chunk(a, 100, 300, "lz4", &lz4);
  b.chunk(bRecords, 50, 300);
  b.finish();
  const auto c = openBytes(b.b);
  std::vector<std::uint32_t> order;
  const auto cursor = c->messages({"/imu"});
  bag::Message m;
  while (cursor->next(m)) order.push_back(m.sequence);
  EXPECT_EQ(order, (std::vector<std::uint32_t>{3, 0, 2, 1, 4}));
  const auto topics = c->topics();
  ASSERT_EQ(topics.size(), 1u);
  EXPECT_EQ(topics[0].count, 5u);
  EXPECT_EQ(topics[0].first, 50);
  EXPECT_EQ(topics[0].last, 300);
}

// Unchunked messages and a chunk in one file, overlapping in time, played for one topic.
TEST(McapReading, MergesUnchunkedMessagesWithChunks) {
  Bytes records;
  test::mcap::frame(records, 0x05, test::mcap::messageBody(1, 10, 15, 15, Bytes{1}).b);
  test::mcap::frame(records, 0x05, test::mcap::messageBody(2, 11, 16, 16, Bytes{2}).b);
  test::mcap::frame(records, 0x05, test::mcap::messageBody(1, 12, 30, 30, Bytes{3}).b);
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/imu");
  b.channel(2, 1, "/other");
  b.message(1, 0, 20, Bytes{4});
  b.chunk(records, 15, 30);
  b.message(1, 1, 10, Bytes{5});
  b.message(1, 2, 30, Bytes{6});  // ties the chunk's last message: file order puts the chunk's first
  b.finish();
  const auto c = openBytes(b.b);
  std::vector<std::uint32_t> order;
  const auto cursor = c->messages({"/imu"});
  bag::Message m;
  while (cursor->next(m)) order.push_back(m.sequence);
  EXPECT_EQ(order, (std::vector<std::uint32_t>{1, 10, 0, 12, 2}));
  EXPECT_EQ(countMessages(*c), 6u);
}

TEST(McapReading, OtherEncodingsAreListedButNotDecodable) {
  Builder b;
  b.schema(1, "foxglove.PointCloud");
  b.channel(1, 1, "/cloud", "protobuf");
  b.channel(2, 0, "/log", "json");
  b.channel(3, 1, "/old", "ros1");
  b.message(1, 0, 1, Bytes{1});
  b.message(2, 0, 2, Bytes{'{', '}'});
  b.message(3, 0, 3, Bytes{0});
  b.finish();
  const auto c = openBytes(b.b);
  std::vector<MessageEncoding> encodings;
  std::vector<std::string> types;
  const auto cursor = c->messages({});
  bag::Message m;
  while (cursor->next(m)) {
    encodings.push_back(m.channel->encoding);
    types.push_back(m.channel->type);
  }
  EXPECT_EQ(encodings,
            (std::vector<MessageEncoding>{MessageEncoding::other, MessageEncoding::other, MessageEncoding::ros1}));
  EXPECT_EQ(types, (std::vector<std::string>{"foxglove.PointCloud", "", "foxglove.PointCloud"}));
  EXPECT_EQ(c->topics().size(), 3u);
}

TEST(McapReading, ChunksWithoutWantedChannelsStayCompressed) {
  // A chunk whose MessageIndex says it holds only /b, with records that would fail to
  // decompress: playing /a must not touch it.
  Bytes a;
  test::mcap::frame(a, 0x05, test::mcap::messageBody(1, 0, 10, 10, Bytes{1}).b);
  Builder b;
  b.schema(1, "sensor_msgs/msg/Imu");
  b.channel(1, 1, "/a");
  b.channel(2, 1, "/b");
  b.chunk(a, 10, 10);
  test::mcap::Fields mi;
  mi.put(std::uint16_t{1}).put(std::uint32_t{16}).put(std::uint64_t{10}).put(std::uint64_t{0});
  b.record(0x07, mi.b);
  const Bytes junk(16, 0xEE);
  Bytes fake;
  test::mcap::frame(fake, 0x05, test::mcap::messageBody(2, 0, 20, 20, Bytes{2}).b);
  b.chunk(fake, 20, 20, "zstd", &junk, 30);
  test::mcap::Fields mi2;
  mi2.put(std::uint16_t{2}).put(std::uint32_t{16}).put(std::uint64_t{20}).put(std::uint64_t{0});
  b.record(0x07, mi2.b);
  b.finish();
  const auto c = openBytes(b.b);
  EXPECT_EQ(countMessages(*c, {"/a"}), 1u);
  EXPECT_THROW(countMessages(*c, {"/b"}), InputError);
}

}  // namespace
}  // namespace thermomap::drivers

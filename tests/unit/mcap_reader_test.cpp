// The MCAP reader on hostile files (issue 13): every length is bounded by what the file can hold
// before anything is allocated, what is not a regular file is refused before it is read, and an
// impossible length is corruption, not a cut. Files are written with the project's McapWriter and
// then mutated in place.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "record/mcap_reader.hpp"
#include "record/mcap_writer.hpp"

namespace hov::record {
namespace {

std::filesystem::path temp(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("hov_mcap_reader_" + std::to_string(getpid()) + "_" + name);
}

/// A small recording: one schema, one channel, `messages` messages of 64 bytes, zstd chunks.
std::string recording(int messages) {
  const auto path = temp("source.mcap");
  {
    McapWriter writer(path.string());
    const auto schema = writer.add_schema("hov::msg::Test", "ros2idl", "struct Test { double x; };");
    const auto channel = writer.add_channel(schema, "hov/test", "cdr");
    std::vector<std::uint8_t> payload(64, 0x42);
    for (int i = 0; i < messages; ++i) {
      writer.write_message(channel, static_cast<std::uint32_t>(i), 1000u + static_cast<std::uint64_t>(i), 0, payload.data(),
                           payload.size());
    }
    writer.close();
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  return bytes;
}

std::string write(const std::string& name, const std::string& bytes) {
  const auto path = temp(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path.string();
}

/// Offset of the first record with opcode `op` (records start after the 8-byte magic).
std::size_t find_record(const std::string& bytes, std::uint8_t op) {
  std::size_t pos = 8;
  while (pos + 9 <= bytes.size()) {
    std::uint64_t length = 0;
    std::memcpy(&length, bytes.data() + pos + 1, 8);  // little-endian host
    if (static_cast<std::uint8_t>(bytes[pos]) == op) return pos;
    pos += 9 + length;
  }
  return std::string::npos;
}

std::string error_of(const std::string& path) {
  try {
    McapReader reader(path);
    reader.read([](const McapMessage&) {});
  } catch (const McapError& e) {
    return e.what();
  }
  return "";
}

TEST(McapReader, ReadsWhatTheWriterWrote) {
  const std::string path = write("good.mcap", recording(50));
  McapReader reader(path);
  int count = 0;
  reader.read([&](const McapMessage& m) {
    EXPECT_EQ(m.size, 64u);
    EXPECT_GT(m.offset, 8u);
    ++count;
  });
  EXPECT_EQ(count, 50);
  EXPECT_FALSE(reader.truncated());
  std::filesystem::remove(path);
}

TEST(McapReader, AChunkClaimingFourGibibytesIsRefusedBeforeAllocating) {
  // Found: an uncompressed size of exactly 2^32 passed the "> 2^32" check and hov_bag info
  // allocated 4.2 GB for a 200 KB file.
  std::string bytes = recording(50);
  const std::size_t chunk = find_record(bytes, 0x06);
  ASSERT_NE(chunk, std::string::npos);
  const std::uint64_t claimed = std::uint64_t{1} << 32;
  std::memcpy(bytes.data() + chunk + 9 + 16, &claimed, 8);  // message start, end (8 + 8), then the size
  const std::string path = write("huge_chunk.mcap", bytes);
  const std::string error = error_of(path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("offset " + std::to_string(chunk)), std::string::npos) << error;
  EXPECT_NE(error.find("4294967296 bytes"), std::string::npos) << error;
  std::filesystem::remove(path);
}

TEST(McapReader, AChunkClaimingFarMoreThanItsCompressedBytesCanHoldIsCorrupt) {
  std::string bytes = recording(50);
  const std::size_t chunk = find_record(bytes, 0x06);
  ASSERT_NE(chunk, std::string::npos);
  const std::uint64_t claimed = std::uint64_t{200} << 20;  // under the absolute cap, far over the ratio
  std::memcpy(bytes.data() + chunk + 9 + 16, &claimed, 8);
  const std::string path = write("ratio.mcap", bytes);
  EXPECT_NE(error_of(path).find("corrupted size field"), std::string::npos) << error_of(path);
  std::filesystem::remove(path);
}

TEST(McapReader, AnImpossibleRecordLengthIsCorruptionNotACut) {
  // Found: a first record of length 2^63 was reported as "cut short, 0 messages" with exit 0.
  std::string bytes = recording(5);
  const std::uint64_t length = std::uint64_t{1} << 63;
  std::memcpy(bytes.data() + 8 + 1, &length, 8);
  const std::string path = write("impossible.mcap", bytes);
  EXPECT_NE(error_of(path).find("offset 8: record length 9223372036854775808 is impossible"), std::string::npos)
      << error_of(path);
  // A real cut (a killed writer) is still read up to its last complete record.
  const std::string full = recording(5);
  const std::string cut = write("cut.mcap", full.substr(0, full.size() - 40));
  McapReader reader(cut);
  EXPECT_NO_THROW(reader.read([](const McapMessage&) {}));
  EXPECT_TRUE(reader.truncated());
  std::filesystem::remove(path);
  std::filesystem::remove(cut);
}

TEST(McapReader, WhatIsNotARegularFileIsRefusedWithoutReadingIt) {
  // Found: /dev/zero grew memory until it failed; a FIFO blocked forever.
  EXPECT_NE(error_of("/dev/zero").find("/dev/zero: is not a regular file"), std::string::npos) << error_of("/dev/zero");
  const auto fifo = temp("fifo.mcap");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error_of(fifo.string()).find("not a regular file"), std::string::npos);  // returns: no writer needed
  std::filesystem::remove(fifo);
  const auto dir = temp("dir.mcap");
  std::filesystem::create_directory(dir);
  EXPECT_NE(error_of(dir.string()).find("is a directory"), std::string::npos) << error_of(dir.string());
  std::filesystem::remove(dir);
  EXPECT_NE(error_of(temp("absent.mcap").string()).find("no such file"), std::string::npos);
}

}  // namespace
}  // namespace hov::record

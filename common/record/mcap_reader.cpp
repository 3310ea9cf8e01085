#include "record/mcap_reader.hpp"

#include "core/config.hpp"

#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>
#include <iterator>

namespace hov::record {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// Bounded little-endian reads over one record's content; running out is a malformed record.
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool ok() const { return ok_; }
  template <class T>
  T le() {
    if (!need(sizeof(T))) return T{};
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(data_[pos_ + i]) << (8 * i);
    pos_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::string str() {
    const auto n = le<std::uint32_t>();
    if (!need(n)) return {};
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  const std::uint8_t* here() const { return data_ + pos_; }
  std::size_t left() const { return size_ - pos_; }
  void skip(std::size_t n) {
    if (need(n)) pos_ += n;
  }

 private:
  bool need(std::size_t n) {
    if (size_ - pos_ < n) ok_ = false;
    return ok_;
  }
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  bool ok_ = true;
};

}  // namespace

McapReader::McapReader(const std::string& path) : path_(path) {
  // A device (/dev/zero), FIFO or directory is refused before reading: it never ends, or blocks.
  if (const char* why = why_not_a_regular_file(path)) throw McapError(path + ": " + why);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError(path + ": cannot open");
  bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (bytes_.size() < 8 || std::memcmp(bytes_.data(), kMagic, 8) != 0) {
    throw McapError(path + ": not an MCAP file (wrong magic at offset 0)");
  }
}

void McapReader::fail(std::size_t offset, const std::string& what) const {
  throw McapError(path_ + ": offset " + std::to_string(offset) + ": " + what);
}

void McapReader::read(const std::function<void(const McapMessage&)>& on_message) {
  truncated_ = has_footer_ = false;
  chunks_ = 0;
  parse_records(bytes_.data() + 8, bytes_.size() - 8, 8, false, on_message);
}

void McapReader::parse_records(const std::uint8_t* data, std::size_t size, std::size_t base_offset, bool in_chunk,
                               const std::function<void(const McapMessage&)>& on_message) {
  std::size_t pos = 0;
  while (pos < size) {
    const std::size_t offset = base_offset + pos;
    if (size - pos < 9) {
      if (in_chunk) fail(offset, "record header cut short inside a chunk");
      // The trailing magic (8 bytes) after the footer, or a file cut short.
      if (!(has_footer_ && size - pos == 8 && std::memcmp(data + pos, kMagic, 8) == 0)) truncated_ = true;
      return;
    }
    const std::uint8_t op = data[pos];
    std::uint64_t length = 0;
    for (int i = 0; i < 8; ++i) length |= static_cast<std::uint64_t>(data[pos + 1 + i]) << (8 * i);
    if (length > size - pos - 9) {
      if (in_chunk) fail(offset, "record longer than its chunk");
      // No writer writes a record this long: the length field itself is corrupted.
      if (length > kMaxRecordBytes) fail(offset, "record length " + std::to_string(length) + " is impossible (corrupted)");
      truncated_ = true;  // a killed writer: everything before this record is good
      return;
    }
    Cursor c(data + pos + 9, static_cast<std::size_t>(length));
    switch (op) {
      case 0x03: {  // Schema
        McapSchema s;
        s.id = c.le<std::uint16_t>();
        s.name = c.str();
        s.encoding = c.str();
        s.data = c.str();
        if (!c.ok() || s.id == 0) fail(offset, "malformed schema record");
        schemas_[s.id] = s;
        break;
      }
      case 0x04: {  // Channel
        McapChannel ch;
        ch.id = c.le<std::uint16_t>();
        ch.schema_id = c.le<std::uint16_t>();
        ch.topic = c.str();
        ch.message_encoding = c.str();
        if (!c.ok()) fail(offset, "malformed channel record");
        if (ch.schema_id != 0 && !schemas_.count(ch.schema_id)) fail(offset, "channel " + ch.topic + " names an unknown schema");
        channels_[ch.id] = ch;
        break;
      }
      case 0x05: {  // Message
        McapMessage m;
        m.channel_id = c.le<std::uint16_t>();
        m.sequence = c.le<std::uint32_t>();
        m.log_time = c.le<std::uint64_t>();
        m.publish_time = c.le<std::uint64_t>();
        if (!c.ok()) fail(offset, "malformed message record");
        if (!channels_.count(m.channel_id)) fail(offset, "message on unknown channel " + std::to_string(m.channel_id));
        m.data = c.here();
        m.size = c.left();
        m.offset = offset;
        on_message(m);
        break;
      }
      case 0x06: {  // Chunk
        if (in_chunk) fail(offset, "chunk inside a chunk");
        c.le<std::uint64_t>();
        c.le<std::uint64_t>();
        const auto uncompressed_size = c.le<std::uint64_t>();
        const auto crc = c.le<std::uint32_t>();
        const std::string compression = c.str();
        const auto records_size = c.le<std::uint64_t>();
        if (!c.ok() || records_size > c.left()) fail(offset, "malformed chunk record");
        // Bounded by what the file can hold before anything is allocated.
        if (uncompressed_size > kMaxChunkBytes) {
          fail(offset, "chunk claims " + std::to_string(uncompressed_size) + " bytes uncompressed (more than " +
                           std::to_string(kMaxChunkBytes) + ")");
        }
        if (compression.empty() ? uncompressed_size != records_size
                                : uncompressed_size > kMaxCompressionRatio * (records_size + 1)) {
          fail(offset, "chunk claims " + std::to_string(uncompressed_size) + " bytes from " + std::to_string(records_size) +
                           " stored (corrupted size field)");
        }
        std::vector<std::uint8_t> records;
        if (compression.empty()) {
          records.assign(c.here(), c.here() + records_size);
        } else if (compression == "zstd") {
          records.resize(static_cast<std::size_t>(uncompressed_size));
          const std::size_t n = ZSTD_decompress(records.data(), records.size(), c.here(), static_cast<std::size_t>(records_size));
          if (ZSTD_isError(n) || n != uncompressed_size) fail(offset, "corrupted chunk (zstd cannot decompress it)");
        } else {
          fail(offset, "chunk compression '" + compression + "' is not supported (none or zstd)");
        }
        if (records.size() != uncompressed_size) fail(offset, "chunk size does not match its header");
        if (crc != 0) {
          const auto actual = static_cast<std::uint32_t>(
              ::crc32(0L, records.data(), static_cast<uInt>(records.size())));
          if (actual != crc) fail(offset, "corrupted chunk (CRC mismatch)");
        }
        ++chunks_;
        parse_records(records.data(), records.size(), offset, true, on_message);
        break;
      }
      case 0x02:  // Footer
        has_footer_ = true;
        break;
      case 0x0F:  // Data End: the summary that follows repeats what was read
        if (in_chunk) fail(offset, "data end inside a chunk");
        break;
      default:  // Header, indexes, statistics, summary offsets, metadata, attachments: skipped
        if (op == 0 || op > 0x0F) fail(offset, "unknown record opcode " + std::to_string(op));
        break;
    }
    pos += 9 + static_cast<std::size_t>(length);
  }
}

}  // namespace hov::record

#pragma once
// Reads the MCAP files McapWriter writes (and other files of format version 0 with uncompressed or
// zstd chunks): walks the records of the data section in order, decompresses chunks and checks
// their CRC. A file cut short (a killed recorder) is read up to its last complete record and
// reported as truncated; a wrong magic, a corrupted chunk or a malformed record is a McapError
// naming the file and the byte offset. No DDS in here.
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace hov::record {

class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct McapSchema {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};

struct McapChannel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
};

struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  const std::uint8_t* data = nullptr;  ///< valid during the callback only
  std::size_t size = 0;
  /// Where its record is: the file offset, or in a chunk, the chunk's offset + the record's
  /// position in the uncompressed records (errors name it).
  std::size_t offset = 0;
};

/// Bounds that make a record's claim impossible rather than a cut (McapReader): a chunk is at
/// most kMaxChunkBytes uncompressed and at most kMaxCompressionRatio times its compressed size
/// (zstd on this project's data makes ~5-20); no record is longer than kMaxRecordBytes.
inline constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{256} << 20;
inline constexpr std::uint64_t kMaxCompressionRatio = 4096;
inline constexpr std::uint64_t kMaxRecordBytes = std::uint64_t{1} << 32;

class McapReader {
 public:
  /// Reads the file into memory and checks the leading magic; throws McapError.
  explicit McapReader(const std::string& path);

  /// Calls `on_message` for every message in file order (schemas and channels are known before
  /// their messages). Throws McapError on a corrupted record; stops quietly at a truncated end.
  void read(const std::function<void(const McapMessage&)>& on_message);

  const std::map<std::uint16_t, McapSchema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, McapChannel>& channels() const { return channels_; }
  bool truncated() const { return truncated_; }
  bool has_footer() const { return has_footer_; }
  std::size_t chunks() const { return chunks_; }
  std::size_t file_size() const { return bytes_.size(); }
  const std::string& path() const { return path_; }

 private:
  void parse_records(const std::uint8_t* data, std::size_t size, std::size_t base_offset, bool in_chunk,
                     const std::function<void(const McapMessage&)>& on_message);
  [[noreturn]] void fail(std::size_t offset, const std::string& what) const;

  std::string path_;
  std::vector<std::uint8_t> bytes_;
  std::map<std::uint16_t, McapSchema> schemas_;
  std::map<std::uint16_t, McapChannel> channels_;
  bool truncated_ = false, has_footer_ = false;
  std::size_t chunks_ = 0;
};

}  // namespace hov::record

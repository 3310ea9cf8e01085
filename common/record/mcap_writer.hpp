#pragma once
// An MCAP writer (https://mcap.dev/spec, format version 0): magic, Header, a data section of
// Schema, Channel and chunked Message records, each chunk followed by its Message Index records,
// Data End, then a summary (Schemas, Channels, Statistics, Chunk Indexes) with Summary Offsets and
// the Footer, so indexed readers can seek. Chunks are optionally compressed with zstd. A chunk is
// closed, and the file flushed, when it reaches `chunk_size` bytes or when `flush_period` has
// passed since its first message: a writer killed mid-run loses at most that period and leaves a
// file a stream reader can read up to the last complete chunk.
//
// Records are opcode (u8), content length (u64 LE), content; strings u32 length + bytes; maps and
// arrays prefixed with their byte length (u32); times u64 ns. No DDS in here: the recorder tool
// (tools/record) gives it the serialized payloads.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace hov::record {

enum class Compression { none, zstd };

struct McapWriterOptions {
  Compression compression = Compression::zstd;
  std::size_t chunk_size = 1 << 20;                         ///< bytes of uncompressed records per chunk
  std::chrono::milliseconds flush_period{1000};             ///< a chunk never stays open longer
  std::string library = "hov_record";
  /// Create `path` and never open an existing file (O_CREAT|O_EXCL, atomic: of two writers
  /// started at once only one gets the name); FileExists when it is there. Default: truncate.
  bool exclusive = false;
};

/// Thrown by an exclusive McapWriter whose path exists (a file, directory or link).
class FileExists : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class McapWriter {
 public:
  /// Opens (truncates) `path`, or with options.exclusive creates it (FileExists if it exists);
  /// throws std::runtime_error naming it.
  McapWriter(const std::string& path, McapWriterOptions options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Returns the schema id (1, 2, ...).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Returns the channel id (1, 2, ...).
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                     std::uint64_t publish_time, const std::uint8_t* data, std::size_t size);
  /// Closes the open chunk if its flush period has passed (call it when idle, too).
  void flush_if_due();
  /// Closes the chunk, writes Data End, the summary and the footer. Idempotent.
  void close();

  std::uint64_t message_count() const { return message_count_; }
  const std::map<std::uint16_t, std::uint64_t>& channel_message_counts() const { return channel_counts_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time, end_time, offset, length;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length, compressed_size, uncompressed_size;
  };
  void write_raw(const std::string& bytes);
  void close_chunk();

  std::FILE* file_ = nullptr;
  std::string path_;
  McapWriterOptions options_;
  std::uint64_t offset_ = 0;
  std::string schemas_, channels_;  // their records, repeated in the summary
  std::uint16_t schema_count_ = 0, channel_count_ = 0;
  // The open chunk.
  std::string chunk_records_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_message_index_;
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::chrono::steady_clock::time_point chunk_opened_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  bool closed_ = false;
};

}  // namespace hov::record

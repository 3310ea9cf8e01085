#include "record/mcap_writer.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace hov::record {

namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

void put_u8(std::string& out, std::uint8_t v) { out.push_back(static_cast<char>(v)); }
template <class T>
void put_le(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff));
}
void put_string(std::string& out, const std::string& s) {
  put_le<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}
std::string record(Opcode op, const std::string& content) {
  std::string out;
  put_u8(out, op);
  put_le<std::uint64_t>(out, content.size());
  out += content;
  return out;
}
std::uint32_t crc32_of(const std::string& bytes) {
  return static_cast<std::uint32_t>(
      ::crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

}  // namespace

McapWriter::McapWriter(const std::string& path, McapWriterOptions options) : path_(path), options_(std::move(options)) {
  if (options_.exclusive) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EEXIST) throw FileExists(path + ": exists (not overwritten)");
      throw std::runtime_error(path + ": cannot create (" + std::strerror(errno) + ")");
    }
    file_ = ::fdopen(fd, "wb");
    if (file_ == nullptr) {
      ::close(fd);
      ::unlink(path.c_str());  // created above, empty
      throw std::runtime_error(path + ": cannot open for writing");
    }
  } else {
    file_ = std::fopen(path.c_str(), "wb");
  }
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot open for writing");
  write_raw(std::string(kMagic, 8));
  std::string header;
  put_string(header, "");  // profile: none (the ros2 profile needs ros2msg/ros2idl schemas)
  put_string(header, options_.library);
  write_raw(record(kHeader, header));
  std::fflush(file_);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {
  }
}

void McapWriter::write_raw(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) throw std::runtime_error(path_ + ": write failed");
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  const auto id = static_cast<std::uint16_t>(++schema_count_);
  std::string c;
  put_le<std::uint16_t>(c, id);
  put_string(c, name);
  put_string(c, encoding);
  put_string(c, data);
  const std::string r = record(kSchema, c);
  schemas_ += r;
  write_raw(r);  // in the data section too, before any message that uses it
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(++channel_count_);
  std::string c;
  put_le<std::uint16_t>(c, id);
  put_le<std::uint16_t>(c, schema_id);
  put_string(c, topic);
  put_string(c, message_encoding);
  std::string map;
  for (const auto& [k, v] : metadata) {
    put_string(map, k);
    put_string(map, v);
  }
  put_le<std::uint32_t>(c, static_cast<std::uint32_t>(map.size()));
  c += map;
  const std::string r = record(kChannel, c);
  channels_ += r;
  write_raw(r);
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                               std::uint64_t publish_time, const std::uint8_t* data, std::size_t size) {
  if (chunk_records_.empty()) {
    chunk_opened_ = std::chrono::steady_clock::now();
    chunk_start_time_ = log_time;
    chunk_end_time_ = log_time;
  }
  chunk_message_index_[channel_id].emplace_back(log_time, chunk_records_.size());
  std::string c;
  put_le<std::uint16_t>(c, channel_id);
  put_le<std::uint32_t>(c, sequence);
  put_le<std::uint64_t>(c, log_time);
  put_le<std::uint64_t>(c, publish_time);
  c.append(reinterpret_cast<const char*>(data), size);
  chunk_records_ += record(kMessage, c);
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);
  if (message_count_ == 0) start_time_ = end_time_ = log_time;
  start_time_ = std::min(start_time_, log_time);
  end_time_ = std::max(end_time_, log_time);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_records_.size() >= options_.chunk_size) close_chunk();
  flush_if_due();
}

void McapWriter::flush_if_due() {
  if (!chunk_records_.empty() && std::chrono::steady_clock::now() - chunk_opened_ >= options_.flush_period) close_chunk();
}

void McapWriter::close_chunk() {
  if (chunk_records_.empty()) return;
  std::string compressed;
  std::string compression;
  if (options_.compression == Compression::zstd) {
    compressed.resize(ZSTD_compressBound(chunk_records_.size()));
    const std::size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_records_.data(), chunk_records_.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error(path_ + ": zstd: " + ZSTD_getErrorName(n));
    compressed.resize(n);
    compression = "zstd";
  } else {
    compressed = chunk_records_;
  }
  std::string c;
  put_le<std::uint64_t>(c, chunk_start_time_);
  put_le<std::uint64_t>(c, chunk_end_time_);
  put_le<std::uint64_t>(c, chunk_records_.size());
  put_le<std::uint32_t>(c, crc32_of(chunk_records_));
  put_string(c, compression);
  put_le<std::uint64_t>(c, compressed.size());
  c += compressed;
  ChunkIndex index{chunk_start_time_, chunk_end_time_, offset_, 0, {}, 0, compressed.size(), chunk_records_.size()};
  const std::string chunk = record(kChunk, c);
  write_raw(chunk);
  index.length = chunk.size();
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_message_index_) {
    std::string m;
    put_le<std::uint16_t>(m, channel);
    put_le<std::uint32_t>(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, position] : entries) {
      put_le<std::uint64_t>(m, time);
      put_le<std::uint64_t>(m, position);
    }
    index.message_index_offsets[channel] = offset_;
    write_raw(record(kMessageIndex, m));
  }
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(index);
  chunk_records_.clear();
  chunk_message_index_.clear();
  std::fflush(file_);
}

void McapWriter::close() {
  if (closed_ || file_ == nullptr) return;
  closed_ = true;
  close_chunk();
  std::string data_end;
  put_le<std::uint32_t>(data_end, 0);  // 0: the data section CRC is not computed
  write_raw(record(kDataEnd, data_end));

  const std::uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    Opcode op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto add_group = [&](Opcode op, const std::string& records) {
    if (records.empty()) return;
    groups.push_back({op, summary_start + summary.size(), records.size()});
    summary += records;
  };
  add_group(kSchema, schemas_);
  add_group(kChannel, channels_);
  std::string stats;
  put_le<std::uint64_t>(stats, message_count_);
  put_le<std::uint16_t>(stats, schema_count_);
  put_le<std::uint32_t>(stats, channel_count_);
  put_le<std::uint32_t>(stats, 0);  // attachments
  put_le<std::uint32_t>(stats, 0);  // metadata
  put_le<std::uint32_t>(stats, static_cast<std::uint32_t>(chunk_indexes_.size()));
  put_le<std::uint64_t>(stats, start_time_);
  put_le<std::uint64_t>(stats, end_time_);
  std::string counts;
  for (const auto& [channel, n] : channel_counts_) {
    put_le<std::uint16_t>(counts, channel);
    put_le<std::uint64_t>(counts, n);
  }
  put_le<std::uint32_t>(stats, static_cast<std::uint32_t>(counts.size()));
  stats += counts;
  add_group(kStatistics, record(kStatistics, stats));
  std::string chunk_index_records;
  for (const auto& ci : chunk_indexes_) {
    std::string c;
    put_le<std::uint64_t>(c, ci.start_time);
    put_le<std::uint64_t>(c, ci.end_time);
    put_le<std::uint64_t>(c, ci.offset);
    put_le<std::uint64_t>(c, ci.length);
    std::string offsets;
    for (const auto& [channel, off] : ci.message_index_offsets) {
      put_le<std::uint16_t>(offsets, channel);
      put_le<std::uint64_t>(offsets, off);
    }
    put_le<std::uint32_t>(c, static_cast<std::uint32_t>(offsets.size()));
    c += offsets;
    put_le<std::uint64_t>(c, ci.message_index_length);
    put_string(c, options_.compression == Compression::zstd ? "zstd" : "");
    put_le<std::uint64_t>(c, ci.compressed_size);
    put_le<std::uint64_t>(c, ci.uncompressed_size);
    chunk_index_records += record(kChunkIndex, c);
  }
  add_group(kChunkIndex, chunk_index_records);
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& g : groups) {
    std::string c;
    put_u8(c, g.op);
    put_le<std::uint64_t>(c, g.start);
    put_le<std::uint64_t>(c, g.length);
    summary += record(kSummaryOffset, c);
  }
  // Footer; its summary CRC covers the summary, the summary offsets and the footer up to the CRC.
  std::string footer_head;
  put_u8(footer_head, kFooter);
  put_le<std::uint64_t>(footer_head, 8 + 8 + 4);
  put_le<std::uint64_t>(footer_head, summary_start);
  put_le<std::uint64_t>(footer_head, summary_offset_start);
  const std::uint32_t crc = crc32_of(summary + footer_head);
  std::string footer = footer_head;
  put_le<std::uint32_t>(footer, crc);
  write_raw(summary);
  write_raw(footer);
  write_raw(std::string(kMagic, 8));
  std::fclose(file_);
  file_ = nullptr;
}

}  // namespace hov::record

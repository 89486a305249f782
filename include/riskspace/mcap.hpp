// A writer of MCAP files (https://mcap.dev/spec), the container Foxglove, Lichtblick and Rerun open: the
// header, schemas and channels, messages in uncompressed chunks each followed by its message indexes, the
// data end with the data section's CRC, and the summary (schemas, channels, statistics, chunk indexes),
// its summary offsets and the footer with the summary's CRC. Little-endian throughout, as the format is.
// Offline code (riskspace export): it allocates freely and throws InputError on I/O failure.
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace riskspace {

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, initial and final XOR 0xFFFFFFFF), the checksum
/// MCAP uses; `crc` continues a running checksum (pass the previous return value; 0 to start).
std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);

/// The record opcodes of the MCAP specification.
namespace mcap {
constexpr char kMagic[] = "\x89MCAP0\r\n";  ///< 8 bytes (the array holds a trailing NUL)
constexpr std::uint8_t kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
                       kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F;
}  // namespace mcap

class McapWriter {
 public:
  /// Creates `path` and writes the magic and the header (`profile` "" as Foxglove's JSON files have,
  /// `library` naming the writer). InputError (source `path`) when the file cannot be written.
  McapWriter(const std::string& path, std::string profile = "", std::string library = "riskspace");
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema (`encoding`, e.g. "jsonschema", and its text); its id (1, 2, ...).
  std::uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// A channel on `topic` with messages in `message_encoding` (e.g. "json"); its id (0, 1, ...).
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// One message; times in nanoseconds. Messages may come in any time order.
  void write(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, std::string_view data);
  /// Writes the last chunk, the data end, the summary and the footer, and closes the file (the destructor
  /// does too, ignoring errors). InputError when the file cannot be written.
  void close();

  /// Chunks are cut when their records reach this many bytes (default 1 MiB).
  void setChunkSize(std::size_t bytes) { chunk_size_ = bytes; }
  std::uint64_t messageCount() const { return message_count_; }
  std::uint32_t chunkCount() const { return chunk_count_; }
  /// Messages per channel id.
  const std::map<std::uint16_t, std::uint64_t>& channelMessageCounts() const { return channel_counts_; }

 private:
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };
  struct ChunkIndex {
    std::uint64_t start, end, offset, length, index_length, size;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };

  void emit(std::string_view bytes);  // to the file, counted in the position and the data CRC
  void flushChunk();

  std::string path_;
  std::ofstream out_;
  bool open_ = false;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_ = 0;
  std::size_t chunk_size_ = 1u << 20;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  // The open chunk: its records, its time span and per channel (log time, offset in the records).
  std::string chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  std::uint32_t chunk_count_ = 0;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
};

}  // namespace riskspace

// The MCAP writer (include/riskspace/mcap.hpp). Record layouts follow the MCAP specification's record
// table: opcode (1 byte), content length (uint64), content; strings and byte arrays with a uint32 length,
// maps and arrays with a uint32 byte length.
#include "riskspace/mcap.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "riskspace/errors.hpp"

namespace riskspace {
namespace {

const std::array<std::uint32_t, 256>& crcTable() {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

// Little-endian serialization into a string.
void u8(std::string& b, std::uint8_t v) { b.push_back(static_cast<char>(v)); }
void u16(std::string& b, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void u32(std::string& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void u64(std::string& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void str(std::string& b, std::string_view s) {
  u32(b, static_cast<std::uint32_t>(s.size()));
  b.append(s);
}
// A record: opcode, content length, content.
std::string record(std::uint8_t op, const std::string& content) {
  std::string r;
  r.reserve(9 + content.size());
  u8(r, op);
  u64(r, content.size());
  r += content;
  return r;
}
std::string stringMap(const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    str(body, k);
    str(body, v);
  }
  std::string out;
  u32(out, static_cast<std::uint32_t>(body.size()));
  return out + body;
}

}  // namespace

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  const auto& t = crcTable();
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (unsigned char ch : bytes) c = t[(c ^ ch) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

McapWriter::McapWriter(const std::string& path, std::string profile, std::string library) : path_(path) {
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError(path, 0, "--mcap", path, "cannot write the MCAP file");
  open_ = true;
  emit(std::string_view(mcap::kMagic, 8));
  std::string h;
  str(h, profile);
  str(h, library);
  emit(record(mcap::kHeader, h));
}

McapWriter::~McapWriter() {
  if (!open_) return;
  try {
    close();
  } catch (...) {
  }
}

void McapWriter::emit(std::string_view bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  position_ += bytes.size();
  data_crc_ = crc32(bytes, data_crc_);
}

namespace {
std::string schemaRecord(std::uint16_t id, const std::string& name, const std::string& encoding, const std::string& data) {
  std::string c;
  u16(c, id);
  str(c, name);
  str(c, encoding);
  str(c, data);
  return record(mcap::kSchema, c);
}
std::string channelRecord(std::uint16_t id, std::uint16_t schema, const std::string& topic, const std::string& encoding,
                          const std::map<std::string, std::string>& metadata) {
  std::string c;
  u16(c, id);
  u16(c, schema);
  str(c, topic);
  str(c, encoding);
  c += stringMap(metadata);
  return record(mcap::kChannel, c);
}
}  // namespace

std::uint16_t McapWriter::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);  // 0 means "no schema"
  schemas_.push_back({id, name, encoding, data});
  // Before the messages that use it, outside chunks (the summary repeats it).
  flushChunk();
  emit(schemaRecord(id, name, encoding, data));
  return id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size());
  channels_.push_back({id, schema_id, topic, message_encoding, metadata});
  flushChunk();
  emit(channelRecord(id, schema_id, topic, message_encoding, metadata));
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::write(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, std::string_view data) {
  std::string c;
  c.reserve(22 + data.size());
  u16(c, channel);
  u32(c, sequence_[channel]++);
  u64(c, log_time_ns);
  u64(c, publish_time_ns);
  c.append(data);
  if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time_ns;
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  chunk_ += record(mcap::kMessage, c);
  if (message_count_ == 0) first_time_ = last_time_ = log_time_ns;
  first_time_ = std::min(first_time_, log_time_ns);
  last_time_ = std::max(last_time_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel];
  if (chunk_.size() >= chunk_size_) flushChunk();
}

void McapWriter::flushChunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci{};
  ci.start = chunk_start_;
  ci.end = chunk_end_;
  ci.offset = position_;
  ci.size = chunk_.size();
  std::string c;
  u64(c, chunk_start_);
  u64(c, chunk_end_);
  u64(c, chunk_.size());        // uncompressed size
  u32(c, crc32(chunk_));        // uncompressed CRC
  str(c, "");                   // compression: none
  u64(c, chunk_.size());        // records, uint64 length
  c += chunk_;
  const std::string rec = record(mcap::kChunk, c);
  ci.length = rec.size();
  emit(rec);
  // Its message indexes, one per channel in the chunk: (log time, offset in the chunk's records) pairs.
  std::uint64_t index_length = 0;
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string m;
    u16(m, channel);
    u32(m, static_cast<std::uint32_t>(16 * entries.size()));
    for (const auto& [t, off] : entries) {
      u64(m, t);
      u64(m, off);
    }
    ci.index_offsets[channel] = position_;
    const std::string r = record(mcap::kMessageIndex, m);
    index_length += r.size();
    emit(r);
  }
  ci.index_length = index_length;
  chunk_indexes_.push_back(ci);
  ++chunk_count_;
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::close() {
  if (!open_) return;
  open_ = false;
  flushChunk();
  {
    std::string c;
    u32(c, data_crc_);
    emit(record(mcap::kDataEnd, c));
  }
  // The summary: groups of schemas, channels, statistics and chunk indexes, each found by a summary offset.
  const std::uint64_t summary_start = position_;
  std::uint32_t summary_crc = 0;
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, const std::string& bytes) {
    if (bytes.empty()) return;
    groups.push_back({op, position_, bytes.size()});
    emit(bytes);
    summary_crc = crc32(bytes, summary_crc);
  };
  std::string schemas, channels, stats, chunks;
  for (const Schema& s : schemas_) schemas += schemaRecord(s.id, s.name, s.encoding, s.data);
  for (const Channel& ch : channels_) channels += channelRecord(ch.id, ch.schema_id, ch.topic, ch.encoding, ch.metadata);
  {
    std::string c;
    u64(c, message_count_);
    u16(c, static_cast<std::uint16_t>(schemas_.size()));
    u32(c, static_cast<std::uint32_t>(channels_.size()));
    u32(c, 0);  // attachments
    u32(c, 0);  // metadata
    u32(c, chunk_count_);
    u64(c, first_time_);
    u64(c, last_time_);
    std::string counts;
    for (const auto& [id, n] : channel_counts_) {
      u16(counts, id);
      u64(counts, n);
    }
    u32(c, static_cast<std::uint32_t>(counts.size()));
    c += counts;
    stats = record(mcap::kStatistics, c);
  }
  for (const ChunkIndex& ci : chunk_indexes_) {
    std::string c;
    u64(c, ci.start);
    u64(c, ci.end);
    u64(c, ci.offset);
    u64(c, ci.length);
    u32(c, static_cast<std::uint32_t>(10 * ci.index_offsets.size()));
    for (const auto& [id, off] : ci.index_offsets) {
      u16(c, id);
      u64(c, off);
    }
    u64(c, ci.index_length);
    str(c, "");
    u64(c, ci.size);  // compressed size (no compression)
    u64(c, ci.size);  // uncompressed size
    chunks += record(mcap::kChunkIndex, c);
  }
  group(mcap::kSchema, schemas);
  group(mcap::kChannel, channels);
  group(mcap::kStatistics, stats);
  group(mcap::kChunkIndex, chunks);
  const std::uint64_t offsets_start = position_;
  std::string offsets;
  for (const Group& g : groups) {
    std::string c;
    u8(c, g.op);
    u64(c, g.start);
    u64(c, g.length);
    offsets += record(mcap::kSummaryOffset, c);
  }
  emit(offsets);
  summary_crc = crc32(offsets, summary_crc);
  // The footer; its CRC covers the summary, the summary offsets and the footer up to the CRC itself.
  std::string footer;
  u8(footer, mcap::kFooter);
  u64(footer, 8 + 8 + 4);
  u64(footer, summary_start);
  u64(footer, offsets_start);
  summary_crc = crc32(footer, summary_crc);
  u32(footer, summary_crc);
  emit(footer);
  emit(std::string_view(mcap::kMagic, 8));
  out_.close();
  if (!out_) throw InputError(path_, 0, "--mcap", path_, "writing the MCAP file failed (disk full?)");
}

}  // namespace riskspace

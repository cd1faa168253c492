#include "mcap.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>

namespace fivebar::recorder::mcap {
namespace {

/// zstd's fastest level: the logger compresses at its ingest rate on a small computer.
constexpr int kZstdLevel = 1;

/// CRC-32 tables for slicing by 8: table[0] is the byte-wise table, table[k] advances k bytes more.
constexpr std::array<std::array<std::uint32_t, 256>, 8> crc_tables() {
  std::array<std::array<std::uint32_t, 256>, 8> tables{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    tables[0][n] = c;
  }
  for (std::uint32_t n = 0; n < 256; ++n) {
    for (std::size_t k = 1; k < 8; ++k)
      tables[k][n] = (tables[k - 1][n] >> 8) ^ tables[0][tables[k - 1][n] & 0xFFu];
  }
  return tables;
}
constexpr auto kCrcTables = crc_tables();

std::span<const std::byte> as_bytes(std::string_view text) noexcept {
  return std::as_bytes(std::span<const char>(text.data(), text.size()));
}

RecorderError damaged(const std::filesystem::path& path, std::uint64_t offset,
                      const std::string& what) {
  return RecorderError(path.string() + ": damaged MCAP file at byte " + std::to_string(offset) +
                       ": " + what);
}

}  // namespace

bool has_magic(std::span<const std::byte> bytes) noexcept {
  return bytes.size() >= kMagic.size() && std::equal(kMagic.begin(), kMagic.end(), bytes.begin());
}

std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc) noexcept {
  const auto& t = kCrcTables;
  crc = ~crc;
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    const auto b = [&](std::size_t k) { return static_cast<std::uint32_t>(bytes[i + k]); };
    const std::uint32_t low = crc ^ (b(0) | b(1) << 8 | b(2) << 16 | b(3) << 24);
    crc = t[7][low & 0xFFu] ^ t[6][(low >> 8) & 0xFFu] ^ t[5][(low >> 16) & 0xFFu] ^
          t[4][low >> 24] ^ t[3][b(4)] ^ t[2][b(5)] ^ t[1][b(6)] ^ t[0][b(7)];
  }
  for (; i < bytes.size(); ++i)
    crc = t[0][(crc ^ static_cast<std::uint32_t>(bytes[i])) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

// --- RecordBuilder

RecordBuilder& RecordBuilder::begin(Op op) {
  record_start_ = out_.size();
  u8(static_cast<std::uint8_t>(op));
  return u64(0);
}

void RecordBuilder::little_endian(std::uint64_t value, std::size_t n) {
  const std::size_t at = out_.size();
  out_.resize(at + n);
  for (std::size_t i = 0; i < n; ++i) out_[at + i] = static_cast<std::byte>(value >> (8 * i));
}

RecordBuilder& RecordBuilder::u8(std::uint8_t value) {
  little_endian(value, 1);
  return *this;
}
RecordBuilder& RecordBuilder::u16(std::uint16_t value) {
  little_endian(value, 2);
  return *this;
}
RecordBuilder& RecordBuilder::u32(std::uint32_t value) {
  little_endian(value, 4);
  return *this;
}
RecordBuilder& RecordBuilder::u64(std::uint64_t value) {
  little_endian(value, 8);
  return *this;
}

RecordBuilder& RecordBuilder::string(std::string_view text) {
  u32(static_cast<std::uint32_t>(text.size()));
  return bytes(as_bytes(text));
}

RecordBuilder& RecordBuilder::bytes(std::span<const std::byte> data) {
  out_.insert(out_.end(), data.begin(), data.end());
  return *this;
}

RecordBuilder& RecordBuilder::string_map(const Metadata& map) {
  const std::size_t length_at = out_.size();
  u32(0);
  for (const auto& [key, value] : map) string(key).string(value);
  patch_u32(length_at, static_cast<std::uint32_t>(out_.size() - length_at - 4));
  return *this;
}

void RecordBuilder::patch_u32(std::size_t at, std::uint32_t value) noexcept {
  for (std::size_t i = 0; i < 4; ++i) out_[at + i] = static_cast<std::byte>(value >> (8 * i));
}

void RecordBuilder::end() {
  const std::uint64_t length = out_.size() - record_start_ - kRecordPrefix;
  for (std::size_t i = 0; i < 8; ++i)
    out_[record_start_ + 1 + i] = static_cast<std::byte>(length >> (8 * i));
}

// --- FieldReader

std::uint64_t FieldReader::little_endian(std::size_t n) {
  if (bytes_.size() - position_ < n) throw RecorderError("record too short");
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < n; ++i)
    value |= static_cast<std::uint64_t>(bytes_[position_ + i]) << (8 * i);
  position_ += n;
  return value;
}

std::uint8_t FieldReader::u8() {
  return static_cast<std::uint8_t>(little_endian(1));
}
std::uint16_t FieldReader::u16() {
  return static_cast<std::uint16_t>(little_endian(2));
}
std::uint32_t FieldReader::u32() {
  return static_cast<std::uint32_t>(little_endian(4));
}
std::uint64_t FieldReader::u64() {
  return little_endian(8);
}

std::span<const std::byte> FieldReader::bytes(std::uint64_t n) {
  if (bytes_.size() - position_ < n) throw RecorderError("record too short");
  const auto view = bytes_.subspan(position_, static_cast<std::size_t>(n));
  position_ += static_cast<std::size_t>(n);
  return view;
}

std::string FieldReader::string() {
  const auto view = bytes(u32());
  return {reinterpret_cast<const char*>(view.data()), view.size()};
}

Metadata FieldReader::string_map() {
  FieldReader entries(bytes(u32()));
  Metadata map;
  while (entries.position() < entries.bytes_.size()) {
    std::string key = entries.string();
    map.insert_or_assign(std::move(key), entries.string());
  }
  return map;
}

// --- writing

void Summary::add_chunk(ChunkIndex chunk, const std::map<std::uint16_t, std::uint64_t>& messages) {
  std::uint64_t in_chunk = 0;
  for (const auto& [channel, count] : messages) {
    channel_message_counts[channel] += count;
    in_chunk += count;
  }
  if (in_chunk > 0) {
    start_time = message_count == 0 ? chunk.start_time : std::min(start_time, chunk.start_time);
    end_time = std::max(end_time, chunk.end_time);
    message_count += in_chunk;
  }
  chunks.push_back(std::move(chunk));
}

ChunkEncoder::ChunkEncoder() : context_(ZSTD_createCCtx()) {
  if (context_ == nullptr) throw RecorderError("cannot create a zstd compression context");
}

ChunkEncoder::~ChunkEncoder() {
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(context_));
}

void append_message_indexes(std::vector<std::byte>& out, std::uint64_t offset,
                            const std::map<std::uint16_t, std::vector<IndexEntry>>& index,
                            ChunkIndex& chunk) {
  RecordBuilder record(out);
  for (const auto& [channel, entries] : index) {
    if (entries.empty()) continue;
    const std::size_t start = out.size();
    chunk.message_index_offsets[channel] = offset + start;
    record.begin(Op::MessageIndex)
        .u16(channel)
        .u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const IndexEntry& entry : entries) record.u64(entry.log_time).u64(entry.offset);
    record.end();
    chunk.message_index_length += out.size() - start;
  }
}

void ChunkEncoder::append(std::vector<std::byte>& out, std::uint64_t offset, const Batch& batch,
                          Summary& summary) {
  records_.clear();
  for (auto& [channel, entries] : index_) entries.clear();
  RecordBuilder record(records_);
  ChunkIndex chunk;
  chunk.start_time = UINT64_MAX;
  std::map<std::uint16_t, std::uint64_t> counts;
  for (const Batch::Row& row : batch.rows()) {
    const auto channel = static_cast<std::uint16_t>(row.topic_id);
    const auto time = static_cast<std::uint64_t>(row.timestamp_ns);
    index_[channel].push_back({time, records_.size()});
    ++counts[channel];
    record.begin(Op::Message).u16(channel).u32(++sequences_[channel]).u64(time).u64(time);
    record.bytes(batch.data(row)).end();
    chunk.start_time = std::min(chunk.start_time, time);
    chunk.end_time = std::max(chunk.end_time, time);
  }
  if (batch.empty()) chunk.start_time = 0;
  chunk.chunk_offset = offset + out.size();
  chunk.compression = kCompression;
  chunk.uncompressed_size = records_.size();
  RecordBuilder chunk_record(out);
  chunk_record.begin(Op::Chunk)
      .u64(chunk.start_time)
      .u64(chunk.end_time)
      .u64(chunk.uncompressed_size)
      .u32(crc32(records_))
      .string(kCompression)
      .u64(0);
  const std::size_t size_at = out.size() - 8;
  const std::size_t bound = ZSTD_compressBound(records_.size());
  out.resize(out.size() + bound);
  const std::size_t compressed =
      ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(context_), out.data() + size_at + 8, bound,
                        records_.data(), records_.size(), kZstdLevel);
  if (ZSTD_isError(compressed) != 0) {
    throw RecorderError(std::string("zstd compression failed: ") + ZSTD_getErrorName(compressed));
  }
  out.resize(size_at + 8 + compressed);
  for (std::size_t i = 0; i < 8; ++i)
    out[size_at + i] = static_cast<std::byte>(static_cast<std::uint64_t>(compressed) >> (8 * i));
  chunk_record.end();
  chunk.compressed_size = compressed;
  chunk.chunk_length = offset + out.size() - chunk.chunk_offset;
  append_message_indexes(out, offset, index_, chunk);
  summary.add_chunk(std::move(chunk), counts);
}

void append_metadata(std::vector<std::byte>& out, const Metadata& metadata) {
  RecordBuilder(out).begin(Op::Metadata).string(kMetadataName).string_map(metadata).end();
}

void append_end(std::vector<std::byte>& out, std::uint64_t offset, const Summary& summary,
                std::uint32_t data_crc) {
  RecordBuilder record(out);
  const std::uint32_t data_section_crc = crc32(out, data_crc);  // before Data End is appended
  record.begin(Op::DataEnd).u32(data_section_crc).end();
  const std::uint64_t summary_start = offset + out.size();
  struct Group {
    Op op;
    std::uint64_t start;
    std::uint64_t length;
  };
  std::vector<Group> groups;
  auto group = [&](Op op, auto&& write) {
    const std::size_t start = out.size();
    write();
    if (out.size() > start) groups.push_back({op, offset + start, out.size() - start});
  };
  group(Op::Schema, [&] { record.bytes(summary.schemas); });
  group(Op::Channel, [&] { record.bytes(summary.channels); });
  group(Op::Statistics, [&] {
    record.begin(Op::Statistics)
        .u64(summary.message_count)
        .u16(summary.schema_count)
        .u32(summary.channel_count)
        .u32(0)  // attachments
        .u32(static_cast<std::uint32_t>(summary.metadata.size()))
        .u32(static_cast<std::uint32_t>(summary.chunks.size()))
        .u64(summary.start_time)
        .u64(summary.end_time)
        .u32(static_cast<std::uint32_t>(summary.channel_message_counts.size() * 10));
    for (const auto& [channel, count] : summary.channel_message_counts)
      record.u16(channel).u64(count);
    record.end();
  });
  group(Op::MetadataIndex, [&] {
    for (const auto& metadata : summary.metadata) {
      record.begin(Op::MetadataIndex)
          .u64(metadata.offset)
          .u64(metadata.length)
          .string(kMetadataName)
          .end();
    }
  });
  group(Op::ChunkIndex, [&] {
    for (const ChunkIndex& chunk : summary.chunks) {
      record.begin(Op::ChunkIndex)
          .u64(chunk.start_time)
          .u64(chunk.end_time)
          .u64(chunk.chunk_offset)
          .u64(chunk.chunk_length)
          .u32(static_cast<std::uint32_t>(chunk.message_index_offsets.size() * 10));
      for (const auto& [channel, at] : chunk.message_index_offsets) record.u16(channel).u64(at);
      record.u64(chunk.message_index_length)
          .string(chunk.compression)
          .u64(chunk.compressed_size)
          .u64(chunk.uncompressed_size)
          .end();
    }
  });
  const std::uint64_t summary_offset_start = offset + out.size();
  for (const Group& g : groups) {
    record.begin(Op::SummaryOffset).u8(static_cast<std::uint8_t>(g.op)).u64(g.start).u64(g.length);
    record.end();
  }
  const std::size_t summary_at = static_cast<std::size_t>(summary_start - offset);
  // The footer's length is fixed and its CRC covers its own first fields: written by hand.
  record.u8(static_cast<std::uint8_t>(Op::Footer)).u64(8 + 8 + 4);
  record.u64(summary_start).u64(summary_offset_start);
  record.u32(crc32(std::span(out).subspan(summary_at)));
  out.insert(out.end(), kMagic.begin(), kMagic.end());
}

// --- reading

void read_chunk(const std::filesystem::path& path, std::span<const std::byte> file,
                const ScannedChunk& chunk, std::vector<std::byte>& out) {
  const auto records = file.subspan(static_cast<std::size_t>(chunk.records_offset),
                                    static_cast<std::size_t>(chunk.compressed_size));
  out.resize(static_cast<std::size_t>(chunk.uncompressed_size));
  if (chunk.compressed) {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), records.data(), records.size());
    if (ZSTD_isError(n) != 0 || n != out.size()) {
      throw damaged(path, chunk.records_offset,
                    "chunk does not decompress to its size" +
                        (ZSTD_isError(n) != 0 ? std::string(": ") + ZSTD_getErrorName(n) : ""));
    }
  } else {
    if (records.size() != out.size()) {
      throw damaged(path, chunk.records_offset, "uncompressed chunk of the wrong size");
    }
    std::copy(records.begin(), records.end(), out.begin());
  }
  if (chunk.crc != 0 && crc32(out) != chunk.crc) {
    throw damaged(path, chunk.records_offset, "chunk fails its CRC");
  }
}

namespace {

/// Keeps the schemas and channels of a scan, wherever their records are.
class ChannelTable {
 public:
  explicit ChannelTable(Scan& scan) : scan_(scan) {}

  void schema(FieldReader fields, std::span<const std::byte> record) {
    const std::uint16_t id = fields.u16();
    if (id == 0 || schemas_.contains(id)) return;
    Schema& schema = schemas_[id];
    schema.name = fields.string();
    schema.encoding = fields.string();
    const auto data = fields.bytes(fields.u32());
    schema.text.assign(reinterpret_cast<const char*>(data.data()), data.size());
    scan_.summary.schemas.insert(scan_.summary.schemas.end(), record.begin(), record.end());
    ++scan_.summary.schema_count;
  }

  void channel(FieldReader fields, std::span<const std::byte> record) {
    ScannedChannel channel;
    channel.id = fields.u16();
    if (known(channel.id)) return;
    const std::uint16_t schema_id = fields.u16();
    channel.topic = fields.string();
    channel.message_encoding = fields.string();
    if (schema_id != 0) {
      const auto it = schemas_.find(schema_id);
      if (it == schemas_.end()) throw RecorderError("channel of an unknown schema");
      channel.schema_name = it->second.name;
      if (it->second.encoding == "omgidl") channel.schema_text = it->second.text;
    }
    scan_.channels.push_back(std::move(channel));
    scan_.summary.channels.insert(scan_.summary.channels.end(), record.begin(), record.end());
    ++scan_.summary.channel_count;
  }

  bool known(std::uint16_t channel) const {
    return std::any_of(scan_.channels.begin(), scan_.channels.end(),
                       [&](const ScannedChannel& c) { return c.id == channel; });
  }

 private:
  struct Schema {
    std::string name;
    std::string encoding;
    std::string text;
  };
  Scan& scan_;
  std::map<std::uint16_t, Schema> schemas_;
};

}  // namespace

Scan scan(const std::filesystem::path& path, std::span<const std::byte> file) {
  Scan result;
  ChannelTable table(result);
  std::vector<std::byte> records;
  std::uint64_t position = kMagic.size();
  result.valid_end = position;
  bool first = true;
  while (file.size() - position >= kRecordPrefix) {
    FieldReader prefix(file.subspan(static_cast<std::size_t>(position), kRecordPrefix));
    const auto op = static_cast<Op>(prefix.u8());
    const std::uint64_t length = prefix.u64();
    if (length > file.size() - position - kRecordPrefix) break;  // cut inside this record
    const auto record =
        file.subspan(static_cast<std::size_t>(position), static_cast<std::size_t>(length) + 9);
    FieldReader fields(record.subspan(kRecordPrefix));
    if (first && op != Op::Header) throw damaged(path, position, "no Header record first");
    first = false;
    try {
      if (op == Op::DataEnd || op == Op::Footer) {
        result.closed = op == Op::DataEnd &&
                        std::equal(kMagic.begin(), kMagic.end(), file.end() - kMagic.size());
        result.valid_end = position;
        return result;
      }
      switch (op) {
        case Op::Schema:
          table.schema(fields, record);
          break;
        case Op::Channel:
          table.channel(fields, record);
          break;
        case Op::Metadata: {
          const std::string name = fields.string();
          Metadata metadata = fields.string_map();
          if (name == kMetadataName) {
            for (auto& [key, value] : metadata) result.metadata.insert_or_assign(key, value);
          }
          result.summary.metadata.push_back({position, record.size()});
          break;
        }
        case Op::Message:
          throw RecorderError("a message outside chunks");
        case Op::Chunk: {
          ChunkIndex index;
          index.start_time = fields.u64();
          index.end_time = fields.u64();
          ScannedChunk chunk;
          chunk.uncompressed_size = fields.u64();
          chunk.crc = fields.u32();
          index.compression = fields.string();
          if (!index.compression.empty() && index.compression != kCompression) {
            throw RecorderError("chunk compression '" + index.compression +
                                "' (this reader knows zstd and none)");
          }
          chunk.compressed = !index.compression.empty();
          chunk.compressed_size = fields.u64();
          chunk.records_offset = position + kRecordPrefix + fields.position();
          static_cast<void>(fields.bytes(chunk.compressed_size));
          read_chunk(path, file, chunk, records);
          const auto chunk_number = static_cast<std::uint32_t>(result.chunks.size());
          std::map<std::uint16_t, std::uint64_t> counts;
          result.missing_indexes.clear();
          FieldReader inner(records);
          while (inner.position() < records.size()) {
            const std::size_t at = inner.position();
            const auto inner_op = static_cast<Op>(inner.u8());
            const auto inner_record = inner.bytes(inner.u64());
            const auto whole = std::span(records).subspan(at, inner.position() - at);
            FieldReader inner_fields(inner_record);
            if (inner_op == Op::Schema) table.schema(inner_fields, whole);
            if (inner_op == Op::Channel) table.channel(inner_fields, whole);
            if (inner_op != Op::Message) continue;
            ScannedMessage message;
            message.channel = inner_fields.u16();
            static_cast<void>(inner_fields.u32());  // sequence
            message.log_time = static_cast<std::int64_t>(inner_fields.u64());
            static_cast<void>(inner_fields.u64());  // publish time
            message.chunk = chunk_number;
            message.offset = static_cast<std::uint32_t>(at + kRecordPrefix + 22);
            message.size = static_cast<std::uint32_t>(inner_record.size() - 22);
            if (!table.known(message.channel)) {
              throw RecorderError("a message of channel " + std::to_string(message.channel) +
                                  ", which has no Channel record before it");
            }
            result.missing_indexes[message.channel].push_back(
                {static_cast<std::uint64_t>(message.log_time), at});
            ++counts[message.channel];
            result.messages.push_back(message);
          }
          index.chunk_offset = position;
          index.chunk_length = record.size();
          index.compressed_size = chunk.compressed_size;
          index.uncompressed_size = chunk.uncompressed_size;
          result.summary.add_chunk(std::move(index), counts);
          result.chunks.push_back(chunk);
          break;
        }
        case Op::MessageIndex: {
          const std::uint16_t channel = fields.u16();
          if (result.missing_indexes.erase(channel) > 0) {
            ChunkIndex& chunk = result.summary.chunks.back();
            chunk.message_index_offsets[channel] = position;
            chunk.message_index_length += record.size();
          }
          break;
        }
        default:  // other records (attachments, private ones) are not the recorder's
          break;
      }
    } catch (const RecorderError& error) {
      if (std::string_view(error.what()).starts_with(path.string())) throw;
      throw damaged(path, position, error.what());
    }
    position += record.size();
    result.valid_end = position;
  }
  return result;
}

MappedFile::MappedFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw RecorderError(path.string() + ": cannot be read: " + std::strerror(errno));
  struct stat status {};
  if (::fstat(fd, &status) != 0 || status.st_size == 0) {
    ::close(fd);
    throw RecorderError(path.string() + ": cannot be read");
  }
  size_ = static_cast<std::size_t>(status.st_size);
  void* map = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) {
    throw RecorderError(path.string() + ": cannot be mapped: " + std::strerror(errno));
  }
  data_ = static_cast<const std::byte*>(map);
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(const_cast<std::byte*>(data_), size_);
}

}  // namespace fivebar::recorder::mcap

#pragma once

// The MCAP format (mcap.dev/spec, major version 0) as far as the recorder uses it: records built
// into byte buffers, parsed with bounds checks, CRC32, zstd chunks, and a data section scanned
// record by record, which works the same on a closed file and on one whose writer was killed.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/recorder/log_writer.hpp"

namespace fivebar::recorder::mcap {

/// Magic bytes at the start and the end of every MCAP file.
inline constexpr std::array<std::byte, 8> kMagic = {
    std::byte{0x89}, std::byte{'M'},  std::byte{'C'},  std::byte{'A'},
    std::byte{'P'},  std::byte{0x30}, std::byte{'\r'}, std::byte{'\n'}};
/// Opcode and content length before every record.
inline constexpr std::size_t kRecordPrefix = 1 + 8;
/// Name of the metadata records holding the log's Metadata (later records override earlier keys).
inline constexpr std::string_view kMetadataName = "fivebar";
inline constexpr std::string_view kCompression = "zstd";

enum class Op : std::uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Statistics = 0x0b,
  Metadata = 0x0c,
  MetadataIndex = 0x0d,
  SummaryOffset = 0x0e,
  DataEnd = 0x0f,
};

/// True when bytes start with kMagic.
bool has_magic(std::span<const std::byte> bytes) noexcept;

/// CRC-32 (ISO-HDLC, zlib's) of bytes, continuing from crc (0 to start).
std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0) noexcept;

/// Appends records to a buffer, little-endian. begin() writes the opcode and a length that end()
/// fills in.
class RecordBuilder {
 public:
  explicit RecordBuilder(std::vector<std::byte>& out) : out_(out) {}
  RecordBuilder& begin(Op op);
  RecordBuilder& u8(std::uint8_t value);
  RecordBuilder& u16(std::uint16_t value);
  RecordBuilder& u32(std::uint32_t value);
  RecordBuilder& u64(std::uint64_t value);
  RecordBuilder& string(std::string_view text);  ///< u32 length, then the bytes
  RecordBuilder& bytes(std::span<const std::byte> data);
  /// Map<string, string>: u32 byte length, then key and value strings.
  RecordBuilder& string_map(const std::map<std::string, std::string, std::less<>>& map);
  /// Writes the content length of the record begun last.
  void end();
  /// Offset in the buffer where the next u32 or u64 length prefix of a group goes.
  std::size_t size() const noexcept { return out_.size(); }
  void patch_u32(std::size_t at, std::uint32_t value) noexcept;

 private:
  void little_endian(std::uint64_t value, std::size_t n);
  std::vector<std::byte>& out_;
  std::size_t record_start_ = 0;
};

/// Reads the fields of one record; throws RecorderError("record too short") past its end.
class FieldReader {
 public:
  explicit FieldReader(std::span<const std::byte> bytes) : bytes_(bytes) {}
  std::uint8_t u8();
  std::uint16_t u16();
  std::uint32_t u32();
  std::uint64_t u64();
  std::string string();
  std::span<const std::byte> bytes(std::uint64_t n);
  std::map<std::string, std::string, std::less<>> string_map();
  std::size_t position() const noexcept { return position_; }

 private:
  std::uint64_t little_endian(std::size_t n);
  std::span<const std::byte> bytes_;
  std::size_t position_ = 0;
};

/// One Message Index entry: log time and the record's offset in the uncompressed chunk.
struct IndexEntry {
  std::uint64_t log_time = 0;
  std::uint64_t offset = 0;
};

/// Where a chunk and its Message Index records are, for its Chunk Index record.
struct ChunkIndex {
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::uint64_t chunk_offset = 0;  ///< of the Chunk record in the file
  std::uint64_t chunk_length = 0;  ///< including opcode and length
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  ///< channel -> offset in file
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

/// What the summary section lists: every record it repeats or indexes, and the statistics.
struct Summary {
  std::vector<std::byte> schemas;   ///< Schema records, as in the data section
  std::vector<std::byte> channels;  ///< Channel records, as in the data section
  std::vector<ChunkIndex> chunks;
  struct MetadataIndex {
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
  };
  std::vector<MetadataIndex> metadata;  ///< every one named kMetadataName
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint64_t start_time = 0;  ///< earliest log time, 0 without messages
  std::uint64_t end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
  /// Counts a chunk's messages into the statistics and remembers its index.
  void add_chunk(ChunkIndex chunk, const std::map<std::uint16_t, std::uint64_t>& messages);
};

/// Encodes batches as chunks; keeps its buffers and compression context between chunks.
class ChunkEncoder {
 public:
  ChunkEncoder();
  ChunkEncoder(const ChunkEncoder&) = delete;
  ChunkEncoder& operator=(const ChunkEncoder&) = delete;
  ~ChunkEncoder();
  /// Appends the batch's rows as one zstd Chunk of Message records (numbered per channel) and one
  /// Message Index record per channel to out, which starts at file offset `offset`; counts them
  /// into summary. Throws RecorderError when compression fails.
  void append(std::vector<std::byte>& out, std::uint64_t offset, const Batch& batch,
              Summary& summary);

 private:
  void* context_;  ///< ZSTD_CCtx
  std::vector<std::byte> records_;
  std::map<std::uint16_t, std::vector<IndexEntry>> index_;
  std::map<std::uint16_t, std::uint32_t> sequences_;
};
/// Appends one Message Index record per channel (offsets: where each record will be in the file,
/// out starting at `offset`) and notes them in chunk.
void append_message_indexes(std::vector<std::byte>& out, std::uint64_t offset,
                            const std::map<std::uint16_t, std::vector<IndexEntry>>& index,
                            ChunkIndex& chunk);
/// Appends a Metadata record named kMetadataName.
void append_metadata(std::vector<std::byte>& out, const Metadata& metadata);
/// Appends Data End, the summary, the summary offsets, the footer and the closing magic; `offset`
/// is where out starts in the file, data_crc the CRC of every byte before out.
void append_end(std::vector<std::byte>& out, std::uint64_t offset, const Summary& summary,
                std::uint32_t data_crc);

/// A topic of an MCAP file: its channel and schema.
struct ScannedChannel {
  std::uint16_t id = 0;
  std::string topic;
  std::string message_encoding;
  std::string schema_name;
  std::string schema_text;
};

/// A message found in a chunk: where its data is once the chunk is decompressed.
struct ScannedMessage {
  std::int64_t log_time = 0;
  std::uint32_t chunk = 0;   ///< into Scan::chunks
  std::uint32_t offset = 0;  ///< of the data in the uncompressed chunk
  std::uint32_t size = 0;    ///< of the data
  std::uint16_t channel = 0;
};

/// A chunk's compressed records.
struct ScannedChunk {
  std::uint64_t records_offset = 0;  ///< of the records field in the file
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t crc = 0;  ///< of the uncompressed records, 0: none
  bool compressed = false;
};

/// The data section read record by record. A file cut inside a record (its writer was killed)
/// scans up to the last whole record; a whole record that is wrong (bad CRC, bad field) throws.
struct Scan {
  std::vector<ScannedChannel> channels;  ///< in the order of the file
  std::vector<ScannedChunk> chunks;
  std::vector<ScannedMessage> messages;  ///< in the order of the file
  Metadata metadata;                     ///< merged from every kMetadataName record
  Summary summary;                       ///< as the summary section should say
  std::uint64_t valid_end = 0;           ///< end of the last whole data-section record
  bool closed = false;                   ///< Data End, summary and footer are there
  /// Channels of the last chunk without their Message Index record (the writer stopped there).
  std::map<std::uint16_t, std::vector<IndexEntry>> missing_indexes;
};

/// Scans a mapped MCAP file (its bytes start with kMagic). Throws RecorderError naming path.
Scan scan(const std::filesystem::path& path, std::span<const std::byte> file);

/// Decompresses (or copies) a scanned chunk's records into out; throws RecorderError on a damaged
/// chunk (bad zstd frame, wrong size, CRC mismatch).
void read_chunk(const std::filesystem::path& path, std::span<const std::byte> file,
                const ScannedChunk& chunk, std::vector<std::byte>& out);

/// A whole file mapped read-only.
class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path);
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();
  std::span<const std::byte> bytes() const noexcept { return {data_, size_}; }

 private:
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace fivebar::recorder::mcap

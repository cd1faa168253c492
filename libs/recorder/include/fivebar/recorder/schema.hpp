#pragma once

// The run log file, in one of two formats (LogFormat): MCAP (mcap.dev, chunked, indexed, zstd) or
// one SQLite database per file in the spirit of rosbag2's sqlite3 storage, readable with the
// sqlite3 tool alone, e.g.
//   sqlite3 run.db3 "SELECT name, type, COUNT(*) FROM messages JOIN topics ON topics.id = topic_id
//   GROUP BY name"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fivebar::recorder {

/// A log file that cannot be written or read: the message names the file and what is wrong.
class RecorderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The formats of a log file; readers tell them apart by their first bytes.
enum class LogFormat { Mcap, Sqlite };
/// "mcap" or "sqlite".
std::string_view format_name(LogFormat format) noexcept;
/// The format called name ("mcap", "sqlite"); throws RecorderError for another name.
LogFormat parse_log_format(std::string_view name);
/// ".mcap" or ".db3".
std::string_view file_extension(LogFormat format) noexcept;

/// Version of the schema below; readers refuse other versions.
inline constexpr int kSchemaVersion = 1;
/// Value of the metadata key "format" of every log file.
inline constexpr std::string_view kFormat = "fivebar-log";

/// The tables of a log file. Timestamps are receive times in ns since the Unix epoch; data is the
/// sample as received, serialized CDR with its 4-byte encapsulation header.
inline constexpr std::string_view kSchemaSql = R"sql(
CREATE TABLE topics (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  type TEXT NOT NULL,
  serialization_format TEXT NOT NULL,
  offered_qos_profiles TEXT NOT NULL
);
CREATE TABLE messages (
  id INTEGER PRIMARY KEY,
  topic_id INTEGER NOT NULL REFERENCES topics (id),
  timestamp INTEGER NOT NULL,
  data BLOB NOT NULL
);
CREATE INDEX messages_timestamp ON messages (timestamp);
CREATE TABLE metadata (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL
);
)sql";

/// Keys of the metadata table (all values are text).
namespace keys {
inline constexpr std::string_view kFormat = "format";                 ///< kFormat
inline constexpr std::string_view kSchemaVersion = "schema_version";  ///< kSchemaVersion
inline constexpr std::string_view kRunId = "run_id";                  ///< run the file belongs to
inline constexpr std::string_view kFileIndex = "file_index";          ///< 0, then +1 per split
inline constexpr std::string_view kRecorder = "recorder";  ///< e.g. fivebar-logd 0.1.0 (commit .)
inline constexpr std::string_view kHost = "host";          ///< host name of the recorder
inline constexpr std::string_view kStartTime = "start_time_ns";  ///< file opened [ns, epoch]
inline constexpr std::string_view kEndTime = "end_time_ns";      ///< last commit [ns, epoch]
inline constexpr std::string_view kRobots = "robots";  ///< robot ids seen, comma separated
inline constexpr std::string_view kLostSamples = "lost_samples";  ///< total lost in this file
inline constexpr std::string_view kLostPrefix = "lost/";  ///< + topic name: lost on that topic
/// + "name/instance" of a service whose heartbeat was seen: "version commit".
inline constexpr std::string_view kServicePrefix = "service/";
/// + topic name: the QoS its writers offered (TopicInfo::offered_qos). MCAP files only: their
/// channel records cannot change, so the QoS found later goes into the metadata record; readers
/// move it into TopicRecord and leave it out of the metadata.
inline constexpr std::string_view kOfferedQosPrefix = "offered_qos/";
}  // namespace keys

/// One recorded topic, a row of the topics table.
struct TopicInfo {
  std::string name;  ///< e.g. fivebar/joint_state
  std::string type;  ///< e.g. fivebar::JointState
  std::string serialization_format = "cdr";
  std::string offered_qos;  ///< QoS of the writers seen, one line each
  /// Self-contained OMG IDL text defining type (MCAP schema, encoding omgidl); empty: none. SQLite
  /// files do not keep it.
  std::string schema{};
  /// Throws RecorderError for an empty name or type.
  void validate() const;
};

}  // namespace fivebar::recorder

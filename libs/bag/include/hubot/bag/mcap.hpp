// MCAP recordings (https://mcap.dev/spec): a chunked, indexed writer that stays readable up to
// its last complete chunk if the process dies, and a reader that checks every length and CRC
// and names the byte offset of anything wrong. Plain C++, no DDS: the recorder, the player,
// `hubot bag` and the learner's demonstration reader share it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace hubot::bag {

/// A file that cannot be written or read; what() names the file and, for reading, the offset.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Compression { kNone, kZstd, kLz4 };
/// "" (none), "zstd" or "lz4": the names MCAP uses in chunk records.
std::string_view compression_name(Compression c);
/// Accepts "none" or "" for no compression; nullopt for anything else.
std::optional<Compression> parse_compression(std::string_view name);

using KeyValues = std::map<std::string, std::string>;

struct Schema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;  ///< e.g. "omgidl"
  std::string data;      ///< e.g. the type's self-contained IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< e.g. "cdr"
  KeyValues metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      ///< [ns] when the recorder received it
  std::uint64_t publish_time = 0;  ///< [ns] when its writer wrote it
  std::span<const std::uint8_t> data;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  /// A chunk is closed and written once its records reach this many bytes (uncompressed).
  std::size_t chunk_size = 1 << 20;
  int zstd_level = 1;
  std::string profile;  ///< MCAP profile ("" for none: Hubot's topics are not ROS messages)
  std::string library = "hubot";
  /// A closed chunk is compressed, checksummed and written by a thread of the writer's, while
  /// the caller fills the next one (at most one chunk in flight: write() waits for it before
  /// handing over another). false: on the caller's thread, inside write().
  bool background = true;
};

/// Writes one MCAP file. Schema and Channel records go into the chunk where they are added,
/// before any message that uses them, and again into the summary; each chunk is written with
/// its message indexes as soon as it is closed, so a killed process leaves a file that reads up
/// to its last complete chunk (and `recover` completes). Errors (a full disk...) throw
/// McapError naming the file and the reason; the bytes already written stay. A chunk written in
/// the background that fails is reported by the next call (write, flush, close, or one that
/// asks what is on disk).
class McapWriter {
 public:
  McapWriter(const std::string& path, const WriterOptions& options = {});
  /// Closes the file if close() was not called (errors are then swallowed).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding, const KeyValues& metadata = {});
  void write(const Message& message);
  /// A Metadata record (written at once, outside chunks).
  void add_metadata(const std::string& name, const KeyValues& values);
  /// Closes the current chunk and writes it (call periodically to bound what a crash loses).
  void flush();
  /// Writes the last chunk, the summary, the footer and the closing magic.
  void close();

  const std::string& path() const;
  /// Bytes in the file so far (chunks not yet flushed not counted).
  std::uint64_t bytes_written() const;
  /// Messages of `channel_id` in the file, as a reader gets them back: those of the chunks whose
  /// records were written (not those of the open chunk, nor of a chunk whose records a failed
  /// write cut off).
  std::uint64_t messages_on_disk(std::uint16_t channel_id) const;
  const Statistics& statistics() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// What a scan found, beyond the records it handed over.
/// A damaged byte range that a recovery skipped, and the messages it held per topic (when the
/// file's own indexes could tell: `counted`).
struct Damage {
  std::uint64_t begin = 0, end = 0;
  std::string problem;
  std::map<std::string, std::uint64_t> messages;
  bool counted = false;
};

struct ScanResult {
  bool complete = false;         ///< footer and closing magic found, every CRC right
  std::uint64_t end_offset = 0;  ///< where the data that could be read ends
  /// Empty if complete; otherwise why reading stopped ("offset 1234: chunk CRC ...").
  std::string problem;
  bool has_summary = false;
  std::optional<Statistics> statistics;  ///< the file's own Statistics record, if any
  std::vector<std::pair<std::string, KeyValues>> metadata;
  std::vector<Damage> skipped;  ///< recover() only: what it stepped over to reach the intact rest
};

/// The log-time jump every reader of a recording refuses unless told otherwise: an hour.
inline constexpr double kMaxLogTimeJumpS = 3600.0;

struct ScanHandlers {
  std::function<void(const Schema&)> schema;
  std::function<void(const Channel&)> channel;
  /// Called for every message in file order; `data` is valid during the call only.
  std::function<void(const Message&)> message;
  /// A strict scan refuses a file whose log time jumps (forward or back) by more than this
  /// between messages [s]: one session's recording, never years to wait or to sample through.
  /// 0: no such check.
  double max_log_time_jump_s = kMaxLogTimeJumpS;
};

/// Reads every record of the data section in order, decompressing chunks and checking CRCs.
/// strict: any malformed or truncated content throws McapError "PATH: offset N: what".
/// It also refuses a jump of log time beyond `max_log_time_jump_s` ("PATH: message N on
/// 'TOPIC': log time jumps ...").
/// lenient (for recovery and `bag info` on a crashed file): stops at the first problem,
/// having handed over everything before it, and says what and where in ScanResult; it judges
/// the bytes only, not the log times.
ScanResult scan(const std::string& path, const ScanHandlers& handlers, bool strict = true);

/// Whether the file at `path` opens with MCAP's magic (false too if it cannot be read): what a
/// command checks before it reads a recording it was given.
bool starts_as_mcap(const std::string& path);

/// Reads a recording message by message, one chunk in memory at a time (for replay), with the
/// checks of a strict scan(): a problem throws McapError "PATH: offset N: what" when reached.
class McapReader {
 public:
  explicit McapReader(const std::string& path);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;
  /// The next message in file order, or null after the last; valid until the next call.
  const Message* next();
  /// The schemas and channels read so far (a message's channel is always among them).
  const std::map<std::uint16_t, Schema>& schemas() const;
  const std::map<std::uint16_t, Channel>& channels() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Rebuilds a complete file from what can be read of `in` (a recording whose writer died, or a
/// damaged one): every schema, channel, metadata and message that is intact. Past a damaged
/// record it resynchronises on the next chunk that checks (found through the summary's chunk
/// indexes when the summary is intact, else by searching), and the summary's schemas and
/// channels stand in for those lost. Returns the scan of `in`: where it ended, why, and every
/// range it skipped with the messages lost there per topic.
ScanResult recover(const std::string& in, const std::string& out,
                   const WriterOptions& options = {});

}  // namespace hubot::bag

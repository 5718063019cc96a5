// The MCAP reader: walks the data section record by record, checks every length against
// what is there, decompresses chunks and checks their CRCs, then the data-section and summary
// CRCs. A chunk's messages are handed over only once the whole chunk has been checked.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>
#include <set>

#include "hubot/bag/mcap.hpp"
#include "mcap_format.hpp"

namespace hubot::bag {
namespace {

/// A problem at a byte offset of the file.
struct FormatError {
  std::uint64_t offset;
  std::string what;
};

/// The file, mapped read-only.
class Mapped {
 public:
  explicit Mapped(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw McapError("cannot open " + path + ": " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw McapError(path + ": not a regular file");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
      if (p == MAP_FAILED) {
        ::close(fd_);
        throw McapError("cannot map " + path + ": " + std::strerror(errno));
      }
      data_ = static_cast<const std::uint8_t*>(p);
    }
  }
  ~Mapped() {
    if (data_) ::munmap(const_cast<std::uint8_t*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
  }
  Mapped(const Mapped&) = delete;
  Mapped& operator=(const Mapped&) = delete;
  std::span<const std::uint8_t> bytes() const { return {data_, size_}; }

 private:
  int fd_ = -1;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
};

/// Reads little-endian fields from a record body; `base` is the body's file offset (for a
/// record inside a chunk, the chunk's), so errors point into the file.
struct Cursor {
  std::span<const std::uint8_t> b;
  std::uint64_t base;
  std::size_t pos = 0;
  std::string_view record;  // what is being read, for errors

  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError{base + pos, std::string(record) + ": " + what};
  }
  void need(std::size_t n, const char* field) const {
    if (b.size() - pos < n)
      fail(std::string(field) + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(b.size() - pos) + " left");
  }
  template <class T>
  T get(const char* field) {
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, b.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  std::span<const std::uint8_t> take(std::uint64_t n, const char* field) {
    need(static_cast<std::size_t>(std::min<std::uint64_t>(n, SIZE_MAX)), field);
    const auto s = b.subspan(pos, static_cast<std::size_t>(n));
    pos += static_cast<std::size_t>(n);
    return s;
  }
  std::string str(const char* field) {
    const auto n = get<std::uint32_t>(field);
    const auto s = take(n, field);
    return {reinterpret_cast<const char*>(s.data()), s.size()};
  }
  KeyValues map(const char* field) {
    const auto n = get<std::uint32_t>(field);
    const auto body = take(n, field);
    Cursor c{body, base + pos - n, 0, record};
    KeyValues m;
    while (c.pos < body.size()) {
      std::string k = c.str(field);
      m[k] = c.str(field);
    }
    return m;
  }
  std::size_t left() const { return b.size() - pos; }
};

const char* record_name(std::uint8_t op) {
  switch (op) {
    case format::kHeader:
      return "Header";
    case format::kFooter:
      return "Footer";
    case format::kSchema:
      return "Schema";
    case format::kChannel:
      return "Channel";
    case format::kMessage:
      return "Message";
    case format::kChunk:
      return "Chunk";
    case format::kMessageIndex:
      return "MessageIndex";
    case format::kChunkIndex:
      return "ChunkIndex";
    case format::kAttachment:
      return "Attachment";
    case format::kAttachmentIndex:
      return "AttachmentIndex";
    case format::kStatistics:
      return "Statistics";
    case format::kMetadata:
      return "Metadata";
    case format::kMetadataIndex:
      return "MetadataIndex";
    case format::kSummaryOffset:
      return "SummaryOffset";
    case format::kDataEnd:
      return "DataEnd";
    default:
      return "record";
  }
}

struct Record {
  std::uint8_t op;
  std::uint64_t offset;  // of the opcode
  Cursor body;
};

/// The record at `pos` of `b` (whose first byte is at file offset `base`).
Record next_record(std::span<const std::uint8_t> b, std::size_t pos, std::uint64_t base) {
  if (b.size() - pos < 9)
    throw FormatError{
        base + pos, "truncated record header (" + std::to_string(b.size() - pos) + " of 9 bytes)"};
  const std::uint8_t op = b[pos];
  std::uint64_t len;
  std::memcpy(&len, b.data() + pos + 1, 8);
  if (len > b.size() - pos - 9)
    throw FormatError{base + pos, std::string(record_name(op)) + " record of " +
                                      std::to_string(len) + " bytes runs past the end (" +
                                      std::to_string(b.size() - pos - 9) + " left)"};
  return {op, base + pos,
          Cursor{b.subspan(pos + 9, static_cast<std::size_t>(len)), base + pos + 9, 0,
                 record_name(op)}};
}

Schema parse_schema(Cursor c) {
  Schema s;
  s.id = c.get<std::uint16_t>("id");
  s.name = c.str("name");
  s.encoding = c.str("encoding");
  s.data = c.str("data");
  if (s.id == 0) c.fail("schema id 0 is reserved");
  return s;
}

Channel parse_channel(Cursor c) {
  Channel ch;
  ch.id = c.get<std::uint16_t>("id");
  ch.schema_id = c.get<std::uint16_t>("schema_id");
  ch.topic = c.str("topic");
  ch.message_encoding = c.str("message_encoding");
  ch.metadata = c.map("metadata");
  return ch;
}

Message parse_message(Cursor c) {
  Message m;
  m.channel_id = c.get<std::uint16_t>("channel_id");
  m.sequence = c.get<std::uint32_t>("sequence");
  m.log_time = c.get<std::uint64_t>("log_time");
  m.publish_time = c.get<std::uint64_t>("publish_time");
  m.data = c.take(c.left(), "data");
  return m;
}

/// A map from channel id to a u64 (counts, offsets), prefixed by its length in bytes.
std::map<std::uint16_t, std::uint64_t> channel_map(Cursor& c, const char* name) {
  const auto n = c.get<std::uint32_t>(name);
  Cursor m{c.take(n, name), c.base + c.pos - n, 0, c.record};
  std::map<std::uint16_t, std::uint64_t> out;
  while (m.left() > 0) {
    const auto id = m.get<std::uint16_t>("channel id");
    out[id] = m.get<std::uint64_t>("value");
  }
  return out;
}

Statistics parse_statistics(Cursor c) {
  Statistics s;
  s.message_count = c.get<std::uint64_t>("message_count");
  s.schema_count = c.get<std::uint16_t>("schema_count");
  s.channel_count = c.get<std::uint32_t>("channel_count");
  s.attachment_count = c.get<std::uint32_t>("attachment_count");
  s.metadata_count = c.get<std::uint32_t>("metadata_count");
  s.chunk_count = c.get<std::uint32_t>("chunk_count");
  s.message_start_time = c.get<std::uint64_t>("message_start_time");
  s.message_end_time = c.get<std::uint64_t>("message_end_time");
  s.channel_message_counts = channel_map(c, "channel_message_counts");
  return s;
}

/// One scan of a file: hands over records as they are checked.
class Scanner {
 public:
  Scanner(std::span<const std::uint8_t> file, const ScanHandlers& h) : file_(file), h_(h) {}

  void run(ScanResult& r) {
    while (step(r)) {
    }
  }

  /// Recovery: schemas and channels known from the summary, handed over before anything else.
  void preload(const std::vector<Schema>& schemas, const std::vector<Channel>& channels) {
    for (const auto& s : schemas) schema(s);
    for (const auto& c : channels)
      if (c.schema_id == 0 || seen_schemas_.count(c.schema_id)) channel(c, 0);
  }

  /// Recovery, after a problem at `at`: goes on from the next record that checks, a chunk
  /// (from `chunk_starts`, else searched byte by byte) or the DataEnd. False if none is left.
  bool resync(ScanResult& r, std::uint64_t at, const std::vector<std::uint64_t>& chunk_starts) {
    header_ = true;
    auto attempt = [&](std::uint64_t q) {
      pos_ = static_cast<std::size_t>(q);
      resumed_ = q;
      try {
        return step(r) || done_;
      } catch (const FormatError&) {
        return false;
      }
    };
    for (const std::uint64_t q : chunk_starts)
      if (q > at && q < file_.size() && attempt(q)) return true;
    for (std::uint64_t q = at + 1; q + 9 <= file_.size(); ++q)
      if ((file_[q] == format::kChunk || file_[q] == format::kDataEnd) && attempt(q)) return true;
    return false;
  }
  std::uint64_t resumed() const { return resumed_; }
  bool done() const { return done_; }

  /// Reads one record of the data section (a chunk with all its messages); false once the
  /// summary and footer have been checked.
  bool step(ScanResult& r) {
    if (done_) return false;
    if (pos_ == 0) {
      if (file_.size() < 8 || std::memcmp(file_.data(), format::kMagic, 8) != 0)
        throw FormatError{0, "not an MCAP file (no MCAP magic at the start)"};
      pos_ = 8;
      r.end_offset = pos_;
    }
    const std::size_t pos = pos_;
    if (pos == file_.size())
      throw FormatError{pos,
                        "file ends without a DataEnd record and footer (writer did not close it)"};
    Record rec = next_record(file_, pos, 0);
    const std::size_t end = pos + 9 + rec.body.b.size();
    if (!header_ && rec.op != format::kHeader)
      throw FormatError{pos,
                        "first record is " + std::string(record_name(rec.op)) + ", not a Header"};
    switch (rec.op) {
      case format::kHeader:
        if (header_) throw FormatError{pos, "second Header record"};
        header_ = true;
        rec.body.str("profile");
        rec.body.str("library");
        break;
      case format::kSchema:
        schema(parse_schema(rec.body));
        break;
      case format::kChannel:
        channel(parse_channel(rec.body), rec.offset);
        break;
      case format::kMessage: {
        const Message m = parse_message(rec.body);
        check_channel(m, rec.offset);
        if (h_.message) h_.message(m);
        break;
      }
      case format::kChunk:
        chunk(rec);
        break;
      case format::kMetadata: {
        std::string name = rec.body.str("name");
        r.metadata.emplace_back(std::move(name), rec.body.map("metadata"));
        break;
      }
      case format::kDataEnd: {
        const auto crc = rec.body.get<std::uint32_t>("data_section_crc");
        if (crc != 0) {
          const std::uint32_t actual = format::crc32(0, file_.data(), pos);
          if (actual != crc)
            throw FormatError{pos, "data section CRC is " + std::to_string(actual) +
                                       ", DataEnd says " + std::to_string(crc)};
        }
        r.end_offset = end;
        summary(end, r);
        done_ = true;
        return false;
      }
      case format::kFooter:
        throw FormatError{pos, "Footer before DataEnd"};
      default:
        break;  // indexes in the data section, attachments, unknown opcodes: skipped
    }
    pos_ = end;
    r.end_offset = end;
    return true;
  }

 private:
  void schema(const Schema& s) {
    if (seen_schemas_.insert(s.id).second && h_.schema) h_.schema(s);
  }
  void channel(const Channel& c, std::uint64_t offset) {
    if (c.schema_id != 0 && !seen_schemas_.count(c.schema_id))
      throw FormatError{offset, "channel " + std::to_string(c.id) + " ('" + c.topic +
                                    "') names schema " + std::to_string(c.schema_id) +
                                    " before any Schema record of that id"};
    if (channels_.insert(c.id).second && h_.channel) h_.channel(c);
  }
  void check_channel(const Message& m, std::uint64_t offset) const {
    if (!channels_.count(m.channel_id))
      throw FormatError{offset, "message on channel " + std::to_string(m.channel_id) +
                                    " before its Channel record"};
  }

  void chunk(Record& rec) {
    Cursor& c = rec.body;
    c.get<std::uint64_t>("message_start_time");
    c.get<std::uint64_t>("message_end_time");
    const auto uncompressed_size = c.get<std::uint64_t>("uncompressed_size");
    const auto crc = c.get<std::uint32_t>("uncompressed_crc");
    const std::string compression = c.str("compression");
    const auto n = c.get<std::uint64_t>("records length");
    const std::uint64_t records_at = c.base + c.pos;
    const auto records = c.take(n, "records");
    if (uncompressed_size > (std::uint64_t{1} << 36))
      throw FormatError{
          rec.offset, "chunk claims " + std::to_string(uncompressed_size) + " uncompressed bytes"};
    std::span<const std::uint8_t> plain = records;
    if (!compression.empty()) {
      try {
        format::decompress(compression, records, uncompressed_size, buffer_);
      } catch (const std::exception& e) {
        throw FormatError{records_at, std::string("chunk: ") + e.what()};
      }
      plain = buffer_;
    } else if (records.size() != uncompressed_size) {
      throw FormatError{rec.offset, "chunk holds " + std::to_string(records.size()) +
                                        " bytes, its header says " +
                                        std::to_string(uncompressed_size)};
    }
    if (crc != 0) {
      const std::uint32_t actual = format::crc32(0, plain.data(), plain.size());
      if (actual != crc)
        throw FormatError{rec.offset, "chunk CRC is " + std::to_string(actual) +
                                          ", its header says " + std::to_string(crc)};
    }
    // First check every record of the chunk, then hand them over: a chunk counts whole or not
    // at all. In a compressed chunk, offsets are of the uncompressed records.
    std::vector<Record> inner;
    std::vector<Schema> schemas;
    std::vector<Channel> channels;
    std::vector<Message> messages;
    try {
      const std::uint64_t base = compression.empty() ? records_at : 0;
      for (std::size_t pos = 0; pos < plain.size();) {
        Record r = next_record(plain, pos, base);
        if (r.op != format::kSchema && r.op != format::kChannel && r.op != format::kMessage)
          throw FormatError{r.offset, std::string(record_name(r.op)) + " record inside a chunk"};
        pos += 9 + r.body.b.size();
        inner.push_back(r);
      }
      std::set<std::uint16_t> known_schemas = seen_schemas_, known_channels = channels_;
      for (const auto& r : inner) {
        if (r.op == format::kSchema) {
          schemas.push_back(parse_schema(r.body));
          known_schemas.insert(schemas.back().id);
        } else if (r.op == format::kChannel) {
          channels.push_back(parse_channel(r.body));
          const auto& added = channels.back();
          if (added.schema_id != 0 && !known_schemas.count(added.schema_id))
            throw FormatError{r.offset, "channel '" + added.topic + "' names schema " +
                                            std::to_string(added.schema_id) +
                                            " before its Schema record"};
          known_channels.insert(added.id);
        } else {
          messages.push_back(parse_message(r.body));
          if (!known_channels.count(messages.back().channel_id))
            throw FormatError{r.offset, "message on channel " +
                                            std::to_string(messages.back().channel_id) +
                                            " before its Channel record"};
        }
      }
    } catch (const FormatError& e) {
      if (compression.empty()) throw;
      throw FormatError{rec.offset, "in the " + compression + " chunk, at uncompressed byte " +
                                        std::to_string(e.offset) + ": " + e.what};
    }
    std::size_t s = 0, ch = 0, m = 0;
    for (const auto& r : inner) {
      if (r.op == format::kSchema)
        schema(schemas[s++]);
      else if (r.op == format::kChannel)
        channel(channels[ch++], rec.offset);
      else if (h_.message)
        h_.message(messages[m++]);
    }
  }

  void summary(std::size_t pos, ScanResult& r) {
    // The footer is the last 20 + 9 bytes before the closing magic.
    const std::size_t size = file_.size();
    if (size < pos + 9 + 20 + 8) throw FormatError{pos, "file ends after DataEnd without a footer"};
    if (std::memcmp(file_.data() + size - 8, format::kMagic, 8) != 0)
      throw FormatError{size - 8, "no MCAP magic at the end"};
    const std::size_t footer_at = size - 8 - 29;
    Record footer = next_record(file_.first(size - 8), footer_at, 0);
    if (footer.op != format::kFooter || footer.body.b.size() != 20)
      throw FormatError{footer_at, "no Footer record before the closing magic"};
    const auto summary_start = footer.body.get<std::uint64_t>("summary_start");
    footer.body.get<std::uint64_t>("summary_offset_start");
    const auto crc = footer.body.get<std::uint32_t>("summary_crc");
    if (summary_start != 0) {
      if (summary_start != pos)
        throw FormatError{footer_at, "footer puts the summary at " + std::to_string(summary_start) +
                                         ", the data section ends at " + std::to_string(pos)};
      r.has_summary = true;
      if (crc != 0) {
        const std::uint32_t actual =
            format::crc32(0, file_.data() + summary_start, footer_at + 9 + 16 - summary_start);
        if (actual != crc)
          throw FormatError{footer_at, "summary CRC is " + std::to_string(actual) +
                                           ", the footer says " + std::to_string(crc)};
      }
      for (std::size_t p = summary_start; p < footer_at;) {
        Record rec = next_record(file_.first(footer_at), p, 0);
        if (rec.op == format::kStatistics) r.statistics = parse_statistics(rec.body);
        p += 9 + rec.body.b.size();
      }
    } else if (pos != footer_at) {
      throw FormatError{pos, std::to_string(footer_at - pos) +
                                 " bytes between DataEnd and the footer, which names no summary"};
    }
    r.complete = true;
    r.end_offset = size;
  }

  std::span<const std::uint8_t> file_;
  const ScanHandlers& h_;
  std::size_t pos_ = 0;
  bool header_ = false, done_ = false;
  std::uint64_t resumed_ = 0;
  std::set<std::uint16_t> seen_schemas_, channels_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace

ScanResult scan(const std::string& path, const ScanHandlers& handlers, bool strict) {
  const Mapped file(path);
  ScanResult r;
  ScanHandlers h = handlers;
  std::map<std::uint16_t, std::string> topics;
  std::uint64_t previous = 0, index = 0;
  const double max_jump_ns = handlers.max_log_time_jump_s * 1e9;  // outlives the handlers below
  if (strict && handlers.max_log_time_jump_s > 0) {
    h.channel = [&](const Channel& c) {
      topics[c.id] = c.topic;
      if (handlers.channel) handlers.channel(c);
    };
    h.message = [&](const Message& m) {
      if (index++ > 0) {
        const std::uint64_t jump =
            m.log_time > previous ? m.log_time - previous : previous - m.log_time;
        if (static_cast<double>(jump) > max_jump_ns)
          throw McapError(
              path + ": message " + std::to_string(index) + " on '" + topics[m.channel_id] +
              "': log time jumps " + (m.log_time > previous ? "forward" : "back") + " from " +
              std::to_string(previous) + " to " + std::to_string(m.log_time) + " ns, more than " +
              std::to_string(handlers.max_log_time_jump_s) + " s: not one session's recording");
      }
      previous = m.log_time;
      if (handlers.message) handlers.message(m);
    };
  }
  try {
    Scanner(file.bytes(), h).run(r);
  } catch (const FormatError& e) {
    r.complete = false;
    r.problem = "offset " + std::to_string(e.offset) + ": " + e.what;
    if (strict) throw McapError(path + ": " + r.problem);
  }
  return r;
}

struct McapReader::Impl {
  explicit Impl(const std::string& p) : path(p), file(p), scanner(file.bytes(), handlers) {
    handlers.schema = [this](const Schema& s) { schemas[s.id] = s; };
    handlers.channel = [this](const Channel& c) { channels[c.id] = c; };
    handlers.message = [this](const Message& m) { pending.push_back(m); };
  }
  std::string path;
  Mapped file;
  ScanHandlers handlers;
  Scanner scanner;
  ScanResult result;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> pending;  // the current chunk's messages
  std::size_t next = 0;
  Message current;
};

McapReader::McapReader(const std::string& path) : impl_(std::make_unique<Impl>(path)) {}
McapReader::~McapReader() = default;

const Message* McapReader::next() {
  auto& m = *impl_;
  try {
    while (m.next >= m.pending.size()) {
      m.pending.clear();
      m.next = 0;
      if (!m.scanner.step(m.result)) return nullptr;
    }
  } catch (const FormatError& e) {
    throw McapError(m.path + ": offset " + std::to_string(e.offset) + ": " + e.what);
  }
  m.current = m.pending[m.next++];
  return &m.current;
}

const std::map<std::uint16_t, Schema>& McapReader::schemas() const { return impl_->schemas; }
const std::map<std::uint16_t, Channel>& McapReader::channels() const { return impl_->channels; }

namespace {

/// What an intact summary says: schemas, channels, and each chunk's place and messages.
struct SummaryIndex {
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  struct Chunk {
    std::uint64_t start = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> message_index;  // channel → MessageIndex offset
  };
  std::vector<Chunk> chunks;
};

std::optional<SummaryIndex> read_summary(std::span<const std::uint8_t> file) {
  try {
    const std::size_t size = file.size();
    if (size < 8 + 8 + 29 || std::memcmp(file.data() + size - 8, format::kMagic, 8) != 0)
      return std::nullopt;
    const std::size_t footer_at = size - 8 - 29;
    Record footer = next_record(file.first(size - 8), footer_at, 0);
    if (footer.op != format::kFooter) return std::nullopt;
    const auto start = footer.body.get<std::uint64_t>("summary_start");
    if (start == 0 || start >= footer_at) return std::nullopt;
    SummaryIndex s;
    for (std::size_t p = static_cast<std::size_t>(start); p < footer_at;) {
      Record rec = next_record(file.first(footer_at), p, 0);
      if (rec.op == format::kSchema) s.schemas.push_back(parse_schema(rec.body));
      if (rec.op == format::kChannel) s.channels.push_back(parse_channel(rec.body));
      if (rec.op == format::kChunkIndex) {
        Cursor& c = rec.body;
        SummaryIndex::Chunk k;
        c.get<std::uint64_t>("message_start_time");
        c.get<std::uint64_t>("message_end_time");
        k.start = c.get<std::uint64_t>("chunk_start_offset");
        k.length = c.get<std::uint64_t>("chunk_length");
        k.message_index = channel_map(c, "message_index_offsets");
        s.chunks.push_back(k);
      }
      p += 9 + rec.body.b.size();
    }
    return s;
  } catch (const FormatError&) {
    return std::nullopt;
  }
}

/// The messages per topic of the chunks that start in [begin, end), from their message indexes.
void count_lost(std::span<const std::uint8_t> file, const SummaryIndex& s, Damage& d) {
  std::map<std::uint16_t, std::string> topics;
  for (const auto& c : s.channels) topics[c.id] = c.topic;
  d.counted = true;
  for (const auto& k : s.chunks) {
    if (k.start >= d.end || k.start + k.length <= d.begin) continue;  // no overlap with the damage
    for (const auto& [channel, offset] : k.message_index) {
      try {
        Record rec = next_record(file, static_cast<std::size_t>(offset), 0);
        if (rec.op != format::kMessageIndex) throw FormatError{offset, "not a MessageIndex"};
        rec.body.get<std::uint16_t>("channel_id");
        const auto n = rec.body.get<std::uint32_t>("records");
        d.messages[topics.count(channel) ? topics[channel]
                                         : "channel " + std::to_string(channel)] += n / 16;
      } catch (const FormatError&) {
        d.counted = false;  // that chunk's index is damaged too
      }
    }
  }
}

}  // namespace

ScanResult recover(const std::string& in, const std::string& out, const WriterOptions& options) {
  McapWriter w(out, options);
  std::map<std::uint16_t, std::uint16_t> schema_ids, channel_ids;
  ScanHandlers h;
  h.schema = [&](const Schema& s) { schema_ids[s.id] = w.add_schema(s.name, s.encoding, s.data); };
  h.channel = [&](const Channel& c) {
    const std::uint16_t schema = c.schema_id == 0 ? 0 : schema_ids.at(c.schema_id);
    channel_ids[c.id] = w.add_channel(schema, c.topic, c.message_encoding, c.metadata);
  };
  h.message = [&](const Message& m) {
    Message copy = m;
    copy.channel_id = channel_ids.at(m.channel_id);
    w.write(copy);
  };
  const Mapped file(in);
  const auto summary = read_summary(file.bytes());
  std::vector<std::uint64_t> chunk_starts;
  if (summary)
    for (const auto& k : summary->chunks) chunk_starts.push_back(k.start);
  std::sort(chunk_starts.begin(), chunk_starts.end());
  ScanResult r;
  Scanner scanner(file.bytes(), h);
  bool preloaded = false;
  while (true) {
    try {
      scanner.run(r);
      break;
    } catch (const FormatError& e) {
      if (r.problem.empty()) r.problem = "offset " + std::to_string(e.offset) + ": " + e.what;
      r.complete = false;
      const bool not_mcap = e.offset == 0 && r.end_offset == 0;
      // Past the damage, the summary's schemas and channels stand in for any that were in it.
      if (summary && !preloaded && !not_mcap) {
        scanner.preload(summary->schemas, summary->channels);
        preloaded = true;
      }
      // The DataEnd after skipped damage cannot check the data section's CRC: that is no news.
      if (!r.skipped.empty() && e.offset < file.bytes().size() &&
          file.bytes()[e.offset] == format::kDataEnd)
        break;
      Damage d;
      d.begin = e.offset;
      d.problem = e.what;
      if (not_mcap || !scanner.resync(r, e.offset, chunk_starts)) {
        d.end = file.bytes().size();
        if (summary) count_lost(file.bytes(), *summary, d);
        r.skipped.push_back(d);
        break;
      }
      d.end = scanner.resumed();  // where the record it resynchronised on starts
      if (summary) count_lost(file.bytes(), *summary, d);
      r.skipped.push_back(d);
      if (scanner.done()) break;
    }
  }
  // Complete only if nothing was stepped over: the scan past the damage may end at a good
  // footer, which says nothing of what was skipped.
  if (!r.skipped.empty()) r.complete = false;
  for (const auto& [name, values] : r.metadata) w.add_metadata(name, values);
  w.close();
  return r;
}

bool starts_as_mcap(const std::string& path) {
  std::uint8_t head[sizeof format::kMagic] = {};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const ssize_t n = ::read(fd, head, sizeof head);
  ::close(fd);
  return n == static_cast<ssize_t>(sizeof head) &&
         std::memcmp(head, format::kMagic, sizeof head) == 0;
}

}  // namespace hubot::bag

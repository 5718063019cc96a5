// The MCAP writer: records accumulate in the current chunk; a closed chunk is compressed and
// written with its message indexes (by the writer's thread while the next one fills, unless
// WriterOptions::background is false), so the file on disk always ends at a record boundary
// that a reader can use (up to the chunk being written when a crash comes).
#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

#include "hubot/bag/mcap.hpp"
#include "mcap_format.hpp"

namespace hubot::bag {

using format::Out;

struct ChunkIndexEntry {
  std::uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

struct MetadataIndexEntry {
  std::uint64_t offset = 0, length = 0;
  std::string name;
};

struct McapWriter::Impl {
  ~Impl() { stop_worker(); }
  std::string path;
  WriterOptions options;
  int fd = -1;
  bool closed = false;
  std::string failure;  // set once a write failed: every later call reports it
  std::atomic<bool> failed{false};

  // The chunk in flight (background): handed over whole, written by the worker; the file's
  // state below (offset, data_crc, chunk_indexes, on_disk, stats.chunk_count) is the worker's
  // while a chunk is in flight, the caller's once idle() returned.
  std::thread worker;
  std::mutex job_mutex;
  std::condition_variable job_cv;
  bool job_pending = false, job_stop = false;
  std::vector<std::uint8_t> job_chunk;
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> job_index;
  std::uint64_t job_start = 0, job_end = 0;

  void start_worker() {
    worker = std::thread([this] {
      std::unique_lock<std::mutex> lock(job_mutex);
      while (true) {
        job_cv.wait(lock, [this] { return job_pending || job_stop; });
        if (!job_pending) return;
        lock.unlock();
        write_job();
        lock.lock();
        job_pending = false;
        job_cv.notify_all();
      }
    });
  }
  void stop_worker() {
    if (!worker.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(job_mutex);
      job_stop = true;
    }
    job_cv.notify_all();
    worker.join();
  }
  /// Waits until no chunk is in flight.
  void idle() {
    if (!worker.joinable()) return;
    std::unique_lock<std::mutex> lock(job_mutex);
    job_cv.wait(lock, [this] { return !job_pending; });
  }
  /// The job's chunk, written: compressed, checksummed, with its message indexes; a failure is
  /// kept for the caller's next call.
  void write_job() {
    try {
      write_chunk();
    } catch (const McapError&) {
      failed.store(true, std::memory_order_release);  // `failure` says why
    }
  }
  std::uint64_t offset = 0;
  std::uint32_t data_crc = 0;

  std::vector<std::uint8_t> chunk;  // uncompressed records of the open chunk
  bool chunk_has_messages = false;
  std::uint64_t chunk_start = 0, chunk_end = 0;
  /// Per channel id: each message's log time and offset in the chunk (a vector: a map lookup
  /// per message costs).
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index;
  std::vector<std::uint64_t> on_disk;  // messages per channel in chunks whose records are written
  std::vector<std::uint8_t> compressed, scratch;

  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<ChunkIndexEntry> chunk_indexes;
  std::vector<MetadataIndexEntry> metadata_indexes;
  Statistics stats;  // its channel_message_counts from channel_counts when read (counted())
  std::vector<std::uint64_t> channel_counts;  // per channel id

  const Statistics& counted() {
    for (std::size_t id = 0; id < channel_counts.size(); ++id)
      stats.channel_message_counts[static_cast<std::uint16_t>(id)] = channel_counts[id];
    return stats;
  }

  /// `failure` is read only once `failed` says it is set (the writer's thread may be setting it).
  void check_usable() {
    if (failed.load(std::memory_order_acquire)) {
      idle();
      throw McapError(failure);
    }
    if (closed) throw McapError(path + ": the recording is already closed");
  }

  /// Writes all of `parts` at the end of the file; on failure the file keeps what was
  /// written before, and the writer refuses to go on.
  void write_all(std::initializer_list<std::span<const std::uint8_t>> parts,
                 bool data_section = true) {
    // One system call for all the parts (a chunk's header, records and indexes).
    std::vector<iovec> iov;
    for (const auto& part : parts) {
      if (data_section) data_crc = format::crc32(data_crc, part.data(), part.size());
      if (!part.empty()) iov.push_back({const_cast<std::uint8_t*>(part.data()), part.size()});
    }
    std::size_t first = 0;
    while (first < iov.size()) {
      const ssize_t n = ::writev(fd, iov.data() + first, static_cast<int>(iov.size() - first));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        failure = path + ": cannot write at offset " + std::to_string(offset) + ": " +
                  (n < 0 ? std::strerror(errno) : "no progress");
        failed.store(true, std::memory_order_release);
        throw McapError(failure);
      }
      offset += static_cast<std::uint64_t>(n);
      // Skip what was written: whole parts, then the front of a partly written one.
      for (auto left = static_cast<std::size_t>(n); left > 0;) {
        if (left >= iov[first].iov_len) {
          left -= iov[first].iov_len;
          ++first;
        } else {
          iov[first].iov_base = static_cast<std::uint8_t*>(iov[first].iov_base) + left;
          iov[first].iov_len -= left;
          left = 0;
        }
      }
    }
  }

  void write_schema_record(Out o, const Schema& s) {
    const auto at = o.begin_record(format::kSchema);
    o.put(s.id);
    o.str(s.name);
    o.str(s.encoding);
    o.str(s.data);
    o.end_record(at);
  }

  void write_channel_record(Out o, const Channel& c) {
    const auto at = o.begin_record(format::kChannel);
    o.put(c.id);
    o.put(c.schema_id);
    o.str(c.topic);
    o.str(c.message_encoding);
    o.map(c.metadata);
    o.end_record(at);
  }

  /// Closes the open chunk and hands it over (background) or writes it (not).
  void flush_chunk() {
    if (chunk.empty()) return;
    idle();  // one chunk in flight at most
    if (failed.load(std::memory_order_acquire)) throw McapError(failure);
    job_chunk.swap(chunk);
    job_index.swap(chunk_index);
    if (chunk_index.size() < job_index.size()) chunk_index.resize(job_index.size());
    job_start = chunk_start;
    job_end = chunk_end;
    chunk_has_messages = false;
    if (!worker.joinable()) {
      write_chunk();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(job_mutex);
      job_pending = true;
    }
    job_cv.notify_all();
  }

  void write_chunk() {
    const std::uint32_t crc = format::crc32(0, job_chunk.data(), job_chunk.size());
    const bool raw = options.compression == Compression::kNone;
    if (!raw) format::compress(options.compression, options.zstd_level, job_chunk, compressed);
    const std::span<const std::uint8_t> records =
        raw ? std::span<const std::uint8_t>(job_chunk) : compressed;
    const std::string_view compression = compression_name(options.compression);

    ChunkIndexEntry e;
    e.start_time = job_start;
    e.end_time = job_end;
    e.offset = offset;
    e.compression = compression;
    e.compressed_size = records.size();
    e.uncompressed_size = job_chunk.size();

    scratch.clear();
    Out h{scratch};
    const std::uint64_t body = 8 + 8 + 8 + 4 + 4 + compression.size() + 8 + records.size();
    h.put<std::uint8_t>(format::kChunk);
    h.put(body);
    h.put(job_start);
    h.put(job_end);
    h.put<std::uint64_t>(job_chunk.size());
    h.put(crc);
    h.str(compression);
    h.put<std::uint64_t>(records.size());
    const std::size_t header_size = scratch.size();
    e.length = header_size + records.size();
    // The message indexes follow the chunk.
    std::uint64_t at = offset + e.length;
    for (std::size_t id = 0; id < job_index.size(); ++id) {
      const auto& entries = job_index[id];
      if (entries.empty()) continue;
      const auto channel = static_cast<std::uint16_t>(id);
      const std::size_t before = scratch.size();
      const auto r = h.begin_record(format::kMessageIndex);
      h.put(channel);
      h.put<std::uint32_t>(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [log_time, where] : entries) {
        h.put(log_time);
        h.put(where);
      }
      h.end_record(r);
      e.message_index_offsets[channel] = at;
      at += scratch.size() - before;
      e.message_index_length += scratch.size() - before;
    }
    const std::span<const std::uint8_t> all(scratch);
    // The data-section CRC over the chunk: an uncompressed chunk's records were just
    // checksummed, so their CRC is combined in rather than computed a second time.
    data_crc = format::crc32(data_crc, scratch.data(), header_size);
    data_crc = raw ? format::crc32_combine(data_crc, crc, records.size())
                   : format::crc32(data_crc, records.data(), records.size());
    data_crc = format::crc32(data_crc, scratch.data() + header_size, scratch.size() - header_size);
    // Its messages are on disk once its records are: a reader takes a chunk whose message
    // indexes are cut off, not one whose records are.
    const std::uint64_t start = offset;
    auto count_on_disk = [&] {
      if (offset - start < header_size + records.size()) return;
      if (on_disk.size() < job_index.size()) on_disk.resize(job_index.size());
      for (std::size_t id = 0; id < job_index.size(); ++id) on_disk[id] += job_index[id].size();
    };
    try {
      write_all({all.first(header_size), records, all.subspan(header_size)}, false);
    } catch (const McapError&) {
      count_on_disk();
      throw;
    }
    count_on_disk();
    chunk_indexes.push_back(std::move(e));
    ++stats.chunk_count;
    job_chunk.clear();
    for (auto& entries : job_index) entries.clear();
  }
};

McapWriter::McapWriter(const std::string& path, const WriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.path = path;
  m.options = options;
  if (options.chunk_size == 0) throw McapError(path + ": chunk size must be positive");
  m.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (m.fd < 0) throw McapError("cannot create " + path + ": " + std::strerror(errno));
  m.chunk.reserve(options.chunk_size + (options.chunk_size >> 3));
  m.job_chunk.reserve(options.chunk_size + (options.chunk_size >> 3));
  std::vector<std::uint8_t> b;
  Out o{b};
  o.bytes(format::kMagic, sizeof(format::kMagic));
  const auto at = o.begin_record(format::kHeader);
  o.str(options.profile);
  o.str(options.library);
  o.end_record(at);
  try {
    m.write_all({b});
  } catch (...) {
    ::close(m.fd);
    throw;
  }
  if (options.background) m.start_worker();
}

McapWriter::~McapWriter() {
  if (!impl_) return;
  try {
    impl_->idle();
    if (!impl_->closed && !impl_->failed.load()) close();
  } catch (...) {
    // A destructor cannot report; close() explicitly to see errors.
  }
  impl_->stop_worker();
  if (impl_->fd >= 0) ::close(impl_->fd);
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  auto& m = *impl_;
  m.check_usable();
  if (m.schemas.size() >= 0xFFFF) throw McapError(m.path + ": too many schemas");
  Schema s{static_cast<std::uint16_t>(m.schemas.size() + 1), name, encoding,
           data};  // 0 = no schema
  m.write_schema_record(Out{m.chunk}, s);
  m.schemas.push_back(s);
  ++m.stats.schema_count;
  return s.id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const KeyValues& metadata) {
  auto& m = *impl_;
  m.check_usable();
  if (schema_id > m.schemas.size())
    throw McapError(m.path + ": channel '" + topic + "' names unknown schema " +
                    std::to_string(schema_id));
  if (m.channels.size() >= 0xFFFF) throw McapError(m.path + ": too many channels");
  Channel c{static_cast<std::uint16_t>(m.channels.size()), schema_id, topic, message_encoding,
            metadata};
  m.write_channel_record(Out{m.chunk}, c);
  m.channels.push_back(c);
  ++m.stats.channel_count;
  m.stats.channel_message_counts[c.id] = 0;
  m.channel_counts.push_back(0);
  return c.id;
}

void McapWriter::write(const Message& msg) {
  auto& m = *impl_;
  m.check_usable();
  if (msg.channel_id >= m.channels.size())
    throw McapError(m.path + ": message on unknown channel " + std::to_string(msg.channel_id));
  const std::uint64_t where = m.chunk.size();
  // The record's 31-byte header in one copy, then the payload (a copy per field cost a fifth of
  // the small messages' throughput).
  std::uint8_t header[1 + 8 + 2 + 4 + 8 + 8];
  const std::uint64_t length = 2 + 4 + 8 + 8 + msg.data.size();
  header[0] = format::kMessage;
  std::memcpy(header + 1, &length, 8);  // little-endian, as Out writes
  std::memcpy(header + 9, &msg.channel_id, 2);
  std::memcpy(header + 11, &msg.sequence, 4);
  std::memcpy(header + 15, &msg.log_time, 8);
  std::memcpy(header + 23, &msg.publish_time, 8);
  m.chunk.insert(m.chunk.end(), header, header + sizeof header);
  m.chunk.insert(m.chunk.end(), msg.data.begin(), msg.data.end());
  if (msg.channel_id >= m.chunk_index.size()) m.chunk_index.resize(msg.channel_id + 1u);
  m.chunk_index[msg.channel_id].emplace_back(msg.log_time, where);
  if (!m.chunk_has_messages) {
    m.chunk_start = m.chunk_end = msg.log_time;
    m.chunk_has_messages = true;
  }
  m.chunk_start = std::min(m.chunk_start, msg.log_time);
  m.chunk_end = std::max(m.chunk_end, msg.log_time);
  auto& s = m.stats;
  if (s.message_count == 0) s.message_start_time = s.message_end_time = msg.log_time;
  s.message_start_time = std::min(s.message_start_time, msg.log_time);
  s.message_end_time = std::max(s.message_end_time, msg.log_time);
  ++s.message_count;
  ++m.channel_counts[msg.channel_id];
  if (m.chunk.size() >= m.options.chunk_size) m.flush_chunk();
}

void McapWriter::add_metadata(const std::string& name, const KeyValues& values) {
  auto& m = *impl_;
  m.check_usable();
  std::vector<std::uint8_t> b;
  Out o{b};
  const auto at = o.begin_record(format::kMetadata);
  o.str(name);
  o.map(values);
  o.end_record(at);
  m.idle();  // after the chunk in flight, in the file's order
  m.check_usable();
  m.metadata_indexes.push_back({m.offset, b.size(), name});
  m.write_all({b});
  ++m.stats.metadata_count;
}

void McapWriter::flush() {
  impl_->check_usable();
  impl_->flush_chunk();
}

void McapWriter::close() {
  auto& m = *impl_;
  m.check_usable();
  m.flush_chunk();
  m.idle();
  m.check_usable();
  std::vector<std::uint8_t> b;
  Out o{b};
  {
    const auto at = o.begin_record(format::kDataEnd);
    o.put(m.data_crc);
    o.end_record(at);
  }
  m.write_all({b}, true);
  b.clear();

  // Summary: one group per record type, then the offsets of the groups, then the footer.
  const std::uint64_t summary_start = m.offset;
  std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
  auto group = [&](std::uint8_t op, auto&& body) {
    const std::size_t before = b.size();
    body();
    if (b.size() > before) groups.emplace_back(op, summary_start + before, b.size() - before);
  };
  group(format::kSchema, [&] {
    for (const auto& s : m.schemas) m.write_schema_record(o, s);
  });
  group(format::kChannel, [&] {
    for (const auto& c : m.channels) m.write_channel_record(o, c);
  });
  group(format::kStatistics, [&] {
    const auto& s = m.counted();
    const auto at = o.begin_record(format::kStatistics);
    o.put(s.message_count);
    o.put(s.schema_count);
    o.put(s.channel_count);
    o.put(s.attachment_count);
    o.put(s.metadata_count);
    o.put(s.chunk_count);
    o.put(s.message_start_time);
    o.put(s.message_end_time);
    o.put<std::uint32_t>(static_cast<std::uint32_t>(s.channel_message_counts.size() * 10));
    for (const auto& [id, n] : s.channel_message_counts) {
      o.put(id);
      o.put(n);
    }
    o.end_record(at);
  });
  group(format::kChunkIndex, [&] {
    for (const auto& e : m.chunk_indexes) {
      const auto at = o.begin_record(format::kChunkIndex);
      o.put(e.start_time);
      o.put(e.end_time);
      o.put(e.offset);
      o.put(e.length);
      o.put<std::uint32_t>(static_cast<std::uint32_t>(e.message_index_offsets.size() * 10));
      for (const auto& [id, where] : e.message_index_offsets) {
        o.put(id);
        o.put(where);
      }
      o.put(e.message_index_length);
      o.str(e.compression);
      o.put(e.compressed_size);
      o.put(e.uncompressed_size);
      o.end_record(at);
    }
  });
  group(format::kMetadataIndex, [&] {
    for (const auto& e : m.metadata_indexes) {
      const auto at = o.begin_record(format::kMetadataIndex);
      o.put(e.offset);
      o.put(e.length);
      o.str(e.name);
      o.end_record(at);
    }
  });
  const std::uint64_t summary_offset_start = summary_start + b.size();
  for (const auto& [op, start, length] : groups) {
    const auto at = o.begin_record(format::kSummaryOffset);
    o.put(op);
    o.put(start);
    o.put(length);
    o.end_record(at);
  }
  // The summary CRC covers everything from the summary start through the footer's
  // summary_offset_start field.
  o.put<std::uint8_t>(format::kFooter);
  o.put<std::uint64_t>(8 + 8 + 4);
  o.put(summary_start);
  o.put(summary_offset_start);
  o.put(format::crc32(0, b.data(), b.size()));
  o.bytes(format::kMagic, sizeof(format::kMagic));
  m.write_all({b}, false);
  m.closed = true;
  if (::close(m.fd) != 0) {
    m.fd = -1;
    m.failure = m.path + ": cannot close: " + std::strerror(errno);
    m.failed.store(true, std::memory_order_release);
    throw McapError(m.failure);
  }
  m.fd = -1;
}

const std::string& McapWriter::path() const { return impl_->path; }
std::uint64_t McapWriter::bytes_written() const {
  impl_->idle();
  return impl_->offset;
}

std::uint64_t McapWriter::messages_on_disk(std::uint16_t channel_id) const {
  impl_->idle();
  return channel_id < impl_->on_disk.size() ? impl_->on_disk[channel_id] : 0;
}
const Statistics& McapWriter::statistics() const {
  impl_->idle();
  return impl_->counted();
}

}  // namespace hubot::bag

// The MCAP writer and reader: round trips with every compression, every truncation and every
// single-byte corruption of a file detected with its offset, recovery after the writer is
// killed, and write errors (unwritable path, full disk).
#include "hubot/bag/mcap.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "hubot/core/testing/scratch.hpp"

namespace {

using namespace hubot::bag;
using ::testing::HasSubstr;

struct Sent {
  std::string topic;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::vector<std::uint8_t> data;
};

struct Got {
  std::vector<Sent> messages;
  std::map<std::uint16_t, Channel> channels;
  std::map<std::uint16_t, Schema> schemas;
};

std::string temp_path(const std::string& name) {
  return (hubot::testing::scratch_dir() / ("hubot_mcap_" + std::to_string(getpid()) + "_" + name))
      .string();
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void write_file(const std::string& path, std::span<const std::uint8_t> b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

/// Writes `n` messages on two topics (sizes 0..300 bytes), flushing a chunk every `per_chunk`.
std::vector<Sent> write_recording(const std::string& path, const WriterOptions& o, int n,
                                  int per_chunk) {
  McapWriter w(path, o);
  const auto s1 = w.add_schema("hubot::msg::RobotState", "omgidl",
                               "module hubot { struct RobotState { long x; }; };");
  const auto s2 =
      w.add_schema("hubot::msg::Pedals", "omgidl", "struct Pedals { boolean engage; };");
  const std::uint16_t c[2] = {w.add_channel(s1, "robot/measured_cp", "cdr", {{"qos", "sensor"}}),
                              w.add_channel(s2, "master/pedals", "cdr", {})};
  const std::string names[2] = {"robot/measured_cp", "master/pedals"};
  w.add_metadata("graph", {{"file", "rig.yaml"}, {"text", "components: []"}});
  std::mt19937 rng(3);
  std::vector<Sent> sent;
  for (int i = 0; i < n; ++i) {
    Sent s{names[i % 2], static_cast<std::uint32_t>(i / 2 + 1),
           1000u + 10u * static_cast<std::uint64_t>(i), 990u + 10u * static_cast<std::uint64_t>(i),
           std::vector<std::uint8_t>(static_cast<std::size_t>(rng() % 300))};
    for (auto& b : s.data) b = static_cast<std::uint8_t>(rng());
    w.write({c[i % 2], s.sequence, s.log_time, s.publish_time, s.data});
    sent.push_back(std::move(s));
    if (per_chunk > 0 && (i + 1) % per_chunk == 0) w.flush();
  }
  w.close();
  return sent;
}

ScanHandlers collect(Got& g) {
  ScanHandlers h;
  h.schema = [&](const Schema& s) { g.schemas[s.id] = s; };
  h.channel = [&](const Channel& c) { g.channels[c.id] = c; };
  h.message = [&](const Message& m) {
    g.messages.push_back({g.channels.at(m.channel_id).topic, m.sequence, m.log_time, m.publish_time,
                          std::vector<std::uint8_t>(m.data.begin(), m.data.end())});
  };
  return h;
}

void expect_same(const std::vector<Sent>& a, const std::vector<Sent>& b, std::size_t n) {
  ASSERT_GE(a.size(), n);
  ASSERT_GE(b.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(a[i].topic, b[i].topic) << i;
    EXPECT_EQ(a[i].sequence, b[i].sequence) << i;
    EXPECT_EQ(a[i].log_time, b[i].log_time) << i;
    EXPECT_EQ(a[i].publish_time, b[i].publish_time) << i;
    EXPECT_EQ(a[i].data, b[i].data) << i;
  }
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, EveryMessageComesBackWithItsSummary) {
  const std::string path = temp_path("roundtrip.mcap");
  WriterOptions o;
  o.compression = GetParam();
  o.chunk_size = 4096;  // several chunks
  const auto sent = write_recording(path, o, 500, 0);
  Got got;
  const ScanResult r = scan(path, collect(got));
  EXPECT_TRUE(r.complete) << r.problem;
  EXPECT_TRUE(r.has_summary);
  ASSERT_EQ(got.messages.size(), sent.size());
  expect_same(got.messages, sent, sent.size());
  ASSERT_EQ(got.schemas.size(), 2u);
  EXPECT_EQ(got.schemas.at(1).encoding, "omgidl");
  EXPECT_EQ(got.channels.at(0).metadata.at("qos"), "sensor");
  ASSERT_TRUE(r.statistics);
  EXPECT_EQ(r.statistics->message_count, 500u);
  EXPECT_EQ(r.statistics->channel_count, 2u);
  EXPECT_EQ(r.statistics->schema_count, 2u);
  EXPECT_GT(r.statistics->chunk_count, 5u);
  EXPECT_EQ(r.statistics->channel_message_counts.at(1), 250u);
  EXPECT_EQ(r.statistics->message_start_time, 1000u);
  EXPECT_EQ(r.statistics->message_end_time, 1000u + 10u * 499u);
  ASSERT_EQ(r.metadata.size(), 1u);
  EXPECT_EQ(r.metadata[0].first, "graph");
  EXPECT_EQ(r.metadata[0].second.at("file"), "rig.yaml");
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd,
                                           Compression::kLz4),
                         [](const auto& p) {
                           const auto n = compression_name(p.param);
                           return n.empty() ? std::string("none") : std::string(n);
                         });

TEST(Mcap, TheReaderGivesMessageAfterMessageAndStopsAtADamagedChunk) {
  const std::string path = temp_path("pull.mcap"), cut = temp_path("pullcut.mcap");
  WriterOptions o;
  o.chunk_size = 2048;
  const auto sent = write_recording(path, o, 300, 0);
  {
    McapReader r(path);
    std::size_t n = 0;
    while (const Message* m = r.next()) {
      ASSERT_LT(n, sent.size());
      EXPECT_EQ(r.channels().at(m->channel_id).topic, sent[n].topic);
      EXPECT_EQ(std::vector<std::uint8_t>(m->data.begin(), m->data.end()), sent[n].data);
      ++n;
    }
    EXPECT_EQ(n, sent.size());
    EXPECT_EQ(r.next(), nullptr);
  }
  const auto bytes = read_file(path);
  write_file(cut, std::span(bytes).first(bytes.size() / 2));
  McapReader r(cut);
  std::size_t n = 0;
  try {
    while (r.next()) ++n;
    ADD_FAILURE() << "a file cut in half read to its end";
  } catch (const McapError& e) {
    EXPECT_THAT(e.what(), HasSubstr(cut + ": offset "));
  }
  EXPECT_GT(n, 0u);
  EXPECT_LT(n, sent.size());
  std::remove(path.c_str());
  std::remove(cut.c_str());
}

TEST(Mcap, CompressionNamesParse) {
  EXPECT_EQ(parse_compression("zstd"), Compression::kZstd);
  EXPECT_EQ(parse_compression("lz4"), Compression::kLz4);
  EXPECT_EQ(parse_compression("none"), Compression::kNone);
  EXPECT_EQ(parse_compression("gzip"), std::nullopt);
}

TEST(Mcap, EveryTruncationIsReportedWithItsOffsetAndKeepsWholeChunks) {
  const std::string path = temp_path("whole.mcap"), cut = temp_path("cut.mcap");
  WriterOptions o;
  o.compression = Compression::kZstd;
  const auto sent = write_recording(path, o, 40, 8);  // 5 chunks of 8 messages
  const auto bytes = read_file(path);
  std::size_t previous = 0;
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    write_file(cut, std::span(bytes).first(n));
    Got got;
    const ScanResult r = scan(cut, collect(got), false);
    ASSERT_FALSE(r.complete) << "cut at " << n;
    ASSERT_THAT(r.problem, HasSubstr("offset ")) << "cut at " << n;
    ASSERT_EQ(got.messages.size() % 8, 0u) << "a partial chunk was handed over, cut at " << n;
    ASSERT_GE(got.messages.size(), previous) << "cut at " << n;  // more file, never fewer messages
    previous = got.messages.size();
    expect_same(got.messages, sent, got.messages.size());
    EXPECT_THROW(scan(cut, {}, true), McapError);
  }
  EXPECT_EQ(previous, sent.size());  // cut just before the end: every chunk is there
  std::remove(path.c_str());
  std::remove(cut.c_str());
}

TEST(Mcap, EverySingleByteCorruptionIsDetected) {
  for (const Compression c : {Compression::kNone, Compression::kLz4}) {
    const std::string path = temp_path("clean.mcap"), bad = temp_path("bad.mcap");
    WriterOptions o;
    o.compression = c;
    write_recording(path, o, 6, 2);
    const auto bytes = read_file(path);
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      auto b = bytes;
      b[i] ^= 0x5A;
      write_file(bad, b);
      try {
        scan(bad, {}, true);
        ADD_FAILURE() << "byte " << i << " of " << bytes.size() << " changed and nothing noticed";
      } catch (const McapError& e) {
        EXPECT_THAT(e.what(), HasSubstr(bad + ": offset ")) << i;
      }
    }
    std::remove(path.c_str());
    std::remove(bad.c_str());
  }
}

TEST(Mcap, NotAnMcapFileAndMissingFilesAreNamed) {
  const std::string path = temp_path("text.mcap");
  write_file(path, std::vector<std::uint8_t>{'h', 'e', 'l', 'l', 'o'});
  try {
    scan(path, {});
    FAIL();
  } catch (const McapError& e) {
    EXPECT_THAT(e.what(), HasSubstr("offset 0: not an MCAP file"));
  }
  std::remove(path.c_str());
  EXPECT_THAT([] { scan("/nonexistent/x.mcap", {}); },
              ::testing::ThrowsMessage<McapError>(HasSubstr("cannot open /nonexistent/x.mcap")));
}

TEST(Mcap, RecoverAfterTheWriterIsKilledKeepsEveryFlushedChunk) {
  const std::string path = temp_path("killed.mcap"), out = temp_path("recovered.mcap");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child records 10 messages per chunk, says how many chunks are on disk, and
    // goes on writing into an open chunk until it is killed.
    close(ready[0]);
    WriterOptions o;
    McapWriter w(path, o);
    const auto s = w.add_schema("T", "omgidl", "struct T { long x; };");
    const auto c = w.add_channel(s, "t", "cdr");
    std::uint8_t payload[16] = {};
    for (std::uint32_t i = 0;; ++i) {
      payload[0] = static_cast<std::uint8_t>(i);
      w.write({c, i, i, i, payload});
      if (i % 10 == 9) {
        w.flush();
        if (i == 49) {
          const char b = 'x';
          if (::write(ready[1], &b, 1) != 1) _exit(2);
        }
      }
      if (i > 49) usleep(100);
    }
  }
  close(ready[1]);
  char b;
  ASSERT_EQ(read(ready[0], &b, 1), 1);
  usleep(20000);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  Got before;
  const ScanResult r0 = scan(path, collect(before), false);
  EXPECT_FALSE(r0.complete);
  EXPECT_GE(before.messages.size(), 50u);
  EXPECT_EQ(before.messages.size() % 10, 0u);

  const ScanResult r = recover(path, out);
  EXPECT_FALSE(r.complete);
  Got after;
  const ScanResult r2 = scan(out, collect(after));
  EXPECT_TRUE(r2.complete);
  ASSERT_EQ(after.messages.size(), before.messages.size());
  for (std::size_t i = 0; i < after.messages.size(); ++i) {
    EXPECT_EQ(after.messages[i].sequence, i);
    EXPECT_EQ(after.messages[i].data[0], static_cast<std::uint8_t>(i));
  }
  std::remove(path.c_str());
  std::remove(out.c_str());
}

TEST(Mcap, TheWritersThreadWritesByteForByteTheFileTheCallersThreadWrites) {
  const std::string a = temp_path("background.mcap"), b = temp_path("inline.mcap");
  for (const auto& [path, background] : {std::pair{a, true}, std::pair{b, false}}) {
    WriterOptions o;
    o.chunk_size = 4096;  // many chunks, each handed over while the next fills
    o.background = background;
    McapWriter w(path, o);
    const auto s = w.add_schema("s", "omgidl", "struct S { long x; };");
    const auto c = w.add_channel(s, "t", "cdr");
    std::vector<std::uint8_t> payload(100);
    for (std::uint32_t i = 0; i < 5000; ++i) {
      payload[i % payload.size()] = static_cast<std::uint8_t>(i);
      w.write({c, i, i * 1000ull, i * 1000ull, payload});
      if (i == 2500) w.add_metadata("middle", {{"i", "2500"}});
    }
    w.close();
  }
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const std::string da((std::istreambuf_iterator<char>(fa)), {}),
      db((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_GT(da.size(), 100'000u);  // many chunks, even compressed
  EXPECT_TRUE(da == db) << "the two files differ (" << da.size() << " and " << db.size()
                        << " bytes)";
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(Mcap, AChunkTheWritersThreadFailsToWriteIsReportedByTheNextWrite) {
  // In a child: a file size limit of 64 KiB makes a chunk's write fail (EFBIG) on the writer's
  // thread; the caller learns it from its next write(), named with the file and the reason.
  const std::string path = temp_path("limited.mcap");
  const pid_t child = fork();
  if (child == 0) {
    signal(SIGXFSZ, SIG_IGN);
    rlimit limit{64 * 1024, 64 * 1024};
    setrlimit(RLIMIT_FSIZE, &limit);
    WriterOptions o;
    o.chunk_size = 4096;
    o.compression = Compression::kNone;
    McapWriter w(path, o);
    const auto c = w.add_channel(w.add_schema("s", "omgidl", "struct S { long x; };"), "t", "cdr");
    std::vector<std::uint8_t> payload(100);
    for (std::uint32_t i = 0; i < 100000; ++i) {
      try {
        w.write({c, i, i * 1000ull, i * 1000ull, payload});
      } catch (const McapError& e) {
        const std::string what = e.what();
        _exit(what.find(path) != std::string::npos &&
                      what.find("File too large") != std::string::npos && i > 100
                  ? 0
                  : 3);
      }
    }
    _exit(2);  // never reported
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "2: the failure never reported; 3: reported wrongly";
  std::remove(path.c_str());
}

TEST(Mcap, WriteErrorsNameTheFileAndTheReason) {
  EXPECT_THAT([] { McapWriter w("/nonexistent/dir/x.mcap"); },
              ::testing::ThrowsMessage<McapError>(
                  HasSubstr("cannot create /nonexistent/dir/x.mcap: No such file or directory")));
  // /dev/full accepts the open and fails every write with ENOSPC.
  try {
    McapWriter w("/dev/full");
    FAIL() << "the header write should fail";
  } catch (const McapError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("/dev/full: cannot write at offset 0: No space left on device"));
  }
}

}  // namespace

namespace {

TEST(Mcap, RecoverGoesPastDamageAndKeepsEveryIntactChunkSayingWhatWasLost) {
  // Once: one flipped byte in chunk 0's opcode recovered 0 of 140 385 messages, although the
  // summary still held every schema and channel. Now every intact chunk is kept and the
  // damaged ranges are reported with the messages lost there per topic. Without a summary
  // (the writer died) it resynchronises by searching; then the messages of a lost chunk are
  // not known, and channels defined only in a lost chunk cannot be recovered.
  for (const bool with_summary : {true, false}) {
    const std::string path = temp_path("damaged.mcap"), out = temp_path("damaged_recovered.mcap");
    WriterOptions o;
    o.compression = Compression::kZstd;
    const auto sent = write_recording(path, o, 200, 20);  // 10 chunks of 20 messages
    auto bytes = read_file(path);
    std::vector<std::size_t> chunks;
    for (std::size_t p = 8; p + 9 <= bytes.size();) {
      std::uint64_t len;
      std::memcpy(&len, bytes.data() + p + 1, 8);
      if (bytes[p] == 0x06) chunks.push_back(p);
      if (bytes[p] == 0x0F) {
        if (!with_summary) bytes.resize(p);  // as if the writer died before the summary
        break;
      }
      p += 9 + static_cast<std::size_t>(len);
    }
    ASSERT_EQ(chunks.size(), 10u);
    if (with_summary) bytes[chunks[0]] = 0x01;  // chunk 0's opcode
    bytes[chunks[4] + 60] ^= 0x5a;              // a byte inside chunk 4's compressed records
    write_file(path, bytes);

    const ScanResult r = recover(path, out);
    EXPECT_FALSE(r.complete);
    Got got;
    ASSERT_TRUE(scan(out, collect(got)).complete);
    const std::size_t first = with_summary ? 20 : 0;  // chunk 0 lost, or kept
    ASSERT_EQ(got.messages.size(), 180u - first) << with_summary;
    expect_same(std::vector<Sent>(sent.begin() + static_cast<long>(first), sent.begin() + 80),
                std::vector<Sent>(got.messages.begin(),
                                  got.messages.begin() + static_cast<long>(80 - first)),
                80 - first);
    expect_same(
        std::vector<Sent>(sent.begin() + 100, sent.end()),
        std::vector<Sent>(got.messages.begin() + static_cast<long>(80 - first), got.messages.end()),
        100);
    std::size_t k = 0;
    if (with_summary) {
      EXPECT_EQ(r.skipped[k].begin, chunks[0]);
      EXPECT_EQ(r.skipped[k].end, chunks[1]);
      ++k;
    }
    ASSERT_GT(r.skipped.size(), k);
    EXPECT_GE(r.skipped[k].begin, chunks[4]);
    EXPECT_LE(r.skipped[k].begin, chunks[4] + 60);
    EXPECT_EQ(r.skipped[k].end, chunks[5]);
    EXPECT_EQ(r.skipped.size(), with_summary ? 2u : 2u)
        << "without a summary the unfinished end is the last";
    for (std::size_t i = 0; i < (with_summary ? 2u : 1u); ++i) {
      EXPECT_EQ(r.skipped[i].counted, with_summary);
      if (with_summary) {
        EXPECT_EQ(r.skipped[i].messages.at("robot/measured_cp"), 10u);
        EXPECT_EQ(r.skipped[i].messages.at("master/pedals"), 10u);
      }
    }
    std::remove(path.c_str());
    std::remove(out.c_str());
  }
}

}  // namespace

namespace {

TEST(Mcap, AStrictScanRefusesALogTimeThatJumpsAndALenientOneJudgesOnlyTheBytes) {
  const std::string path = temp_path("jump.mcap");
  {
    McapWriter w(path);
    const auto ch = w.add_channel(w.add_schema("T", "omgidl", "struct T { long a; };"),
                                  "robot/measured_cp", "cdr");
    const std::vector<std::uint8_t> data = {0, 1, 0, 0, 1, 0, 0, 0};
    // Two messages of 2026, then one 3601 s later, then one back at 0.
    for (const std::uint64_t t :
         std::vector<std::uint64_t>{1'798'000'000'000'000'000u, 1'798'000'000'020'000'000u,
                                    1'798'003'601'020'000'000u, 0u})
      w.write({ch, 1, t, t, data});
    w.close();
  }
  std::uint64_t seen = 0;
  ScanHandlers h{nullptr, nullptr, [&](const Message&) { ++seen; }};
  try {
    scan(path, h);
    ADD_FAILURE() << "a jump of 3601 s was read";
  } catch (const McapError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr(path + ": message 3 on 'robot/measured_cp': log time jumps forward from "
                                 "1798000000020000000 to 1798003601020000000 ns, more than 3600"));
  }
  EXPECT_EQ(seen, 2u) << "nothing after the jump is handed over";
  // A longer jump allowed, the one back to 0 is refused.
  h.max_log_time_jump_s = 7200;
  EXPECT_THROW(scan(path, h), McapError);
  // No check, or lenient: every message.
  seen = 0;
  h.max_log_time_jump_s = 0;
  EXPECT_TRUE(scan(path, h).complete);
  EXPECT_EQ(seen, 4u);
  seen = 0;
  h.max_log_time_jump_s = kMaxLogTimeJumpS;
  EXPECT_TRUE(scan(path, h, false).complete);
  EXPECT_EQ(seen, 4u);
  std::filesystem::remove(path);
}

}  // namespace

namespace {

TEST(Mcap, RecoverJudgesDamageAsTheScanDoesForEverySingleByteCorruption) {
  // A chunk with a wrong CRC, an unknown compression, an undefined channel: recover once said
  // "is complete" and copied 0 of 100 messages, while info and play called the file damaged.
  for (const Compression c : {Compression::kNone, Compression::kLz4}) {
    const std::string path = temp_path("whole.mcap"), bad = temp_path("hurt.mcap"),
                      out = temp_path("back.mcap");
    WriterOptions o;
    o.compression = c;
    const auto sent = write_recording(path, o, 6, 2);
    const auto bytes = read_file(path);
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      auto b = bytes;
      b[i] ^= 0x5A;
      write_file(bad, b);
      const ScanResult judged = scan(bad, {}, false);
      ScanResult r;
      try {
        r = recover(bad, out);
      } catch (const McapError& e) {
        continue;  // named: nothing of an MCAP file (the magic)
      } catch (const std::exception& e) {
        ADD_FAILURE() << "byte " << i << ": " << e.what();
        continue;
      }
      EXPECT_EQ(r.complete, judged.complete)
          << "byte " << i << " of " << bytes.size() << ": " << judged.problem;
      if (r.complete) {
        std::uint64_t kept = 0;
        scan(out, {nullptr, nullptr, [&](const Message&) { ++kept; }});
        EXPECT_EQ(kept, sent.size()) << "byte " << i << ": complete, yet messages were dropped";
      }
    }
    for (const auto& p : {path, bad, out}) std::remove(p.c_str());
  }
}

}  // namespace

namespace {

/// Raw MCAP records, for files the writer would never make.
struct Raw {
  std::vector<std::uint8_t> b;
  template <class T>
  Raw& put(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      b.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
    return *this;
  }
  Raw& text(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
  Raw& bytes(const std::vector<std::uint8_t>& x) {
    b.insert(b.end(), x.begin(), x.end());
    return *this;
  }
};
std::vector<std::uint8_t> record(std::uint8_t op, const Raw& body) {
  Raw r;
  r.put(op).put(static_cast<std::uint64_t>(body.b.size())).bytes(body.b);
  return r.b;
}
/// CRC-32 (IEEE), bit by bit: the test's own, not the reader's.
std::uint32_t crc_of(const std::vector<std::uint8_t>& d) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const std::uint8_t byte : d) {
    c ^= byte;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}
std::vector<std::uint8_t> schema_record(std::uint16_t id) {
  Raw r;
  r.put(id).text("T").text("omgidl").text("struct T { long a; };");
  return record(0x03, r);
}
std::vector<std::uint8_t> channel_record(std::uint16_t id, std::uint16_t schema) {
  Raw r;
  r.put(id).put(schema).text("robot/measured_cp").text("cdr").put(std::uint32_t{0});
  return record(0x04, r);
}
std::vector<std::uint8_t> messages_records(int n) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < n; ++i) {
    Raw r;
    r.put(std::uint16_t{1})
        .put(static_cast<std::uint32_t>(i + 1))
        .put(std::uint64_t(1000 + i))
        .put(std::uint64_t(1000 + i));
    r.bytes({0, 1, 0, 0, 1, 0, 0, 0});
    const auto m = record(0x05, r);
    out.insert(out.end(), m.begin(), m.end());
  }
  return out;
}
std::vector<std::uint8_t> chunk_record(const std::vector<std::uint8_t>& records,
                                       const std::string& compression, std::uint32_t crc) {
  Raw r;
  r.put(std::uint64_t{1000})
      .put(std::uint64_t{1100})
      .put(static_cast<std::uint64_t>(records.size()))
      .put(crc);
  r.text(compression).put(static_cast<std::uint64_t>(records.size())).bytes(records);
  return record(0x06, r);
}
/// A whole file: header, `records`, DataEnd (its CRC right), a footer without a summary.
void write_raw(const std::string& path, const std::vector<std::vector<std::uint8_t>>& records) {
  const std::vector<std::uint8_t> magic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  Raw head;
  head.text("").text("hubot");
  std::vector<std::uint8_t> d = magic;
  const auto h = record(0x01, head);
  d.insert(d.end(), h.begin(), h.end());
  for (const auto& r : records) d.insert(d.end(), r.begin(), r.end());
  Raw end;
  end.put(crc_of(d));
  const auto de = record(0x0F, end);
  d.insert(d.end(), de.begin(), de.end());
  Raw foot;
  foot.put(std::uint64_t{0}).put(std::uint64_t{0}).put(std::uint32_t{0});
  const auto f = record(0x02, foot);
  d.insert(d.end(), f.begin(), f.end());
  d.insert(d.end(), magic.begin(), magic.end());
  write_file(path, d);
}

TEST(Mcap, RecoverCallsEveryDamagedChunkDamageAsInfoAndPlayDo) {
  // Each once "is complete; 0 messages copied", 100 messages dropped, exit 0.
  const auto msgs = messages_records(100);
  struct Case {
    std::string name;
    std::vector<std::vector<std::uint8_t>> records;
  };
  const std::vector<Case> cases = {
      {"a chunk with a wrong CRC",
       {schema_record(1), channel_record(1, 1), chunk_record(msgs, "", 12345)}},
      {"an unknown compression",
       {schema_record(1), channel_record(1, 1), chunk_record(msgs, "brotli", crc_of(msgs))}},
      {"an undefined channel", {schema_record(1), chunk_record(msgs, "", crc_of(msgs))}},
      {"an undefined schema", {channel_record(1, 7), chunk_record(msgs, "", crc_of(msgs))}},
      {"a nested chunk",
       {schema_record(1), channel_record(1, 1),
        chunk_record(chunk_record(msgs, "", crc_of(msgs)), "", 0)}},
  };
  const std::string path = temp_path("crafted.mcap"), out = temp_path("crafted_out.mcap");
  for (const auto& c : cases) {
    write_raw(path, c.records);
    const ScanResult judged = scan(path, {}, false);
    EXPECT_FALSE(judged.complete) << c.name;
    EXPECT_THROW(scan(path, {}), McapError) << c.name;
    const ScanResult r = recover(path, out);
    EXPECT_FALSE(r.complete) << c.name << ": recover called it complete";
    EXPECT_FALSE(r.skipped.empty()) << c.name;
  }
  // The same file whole: complete, every message.
  write_raw(path, {schema_record(1), channel_record(1, 1), chunk_record(msgs, "", crc_of(msgs))});
  EXPECT_TRUE(scan(path, {}).complete);
  EXPECT_TRUE(recover(path, out).complete);
  std::uint64_t kept = 0;
  scan(out, {nullptr, nullptr, [&](const Message&) { ++kept; }});
  EXPECT_EQ(kept, 100u);
  std::remove(path.c_str());
  std::remove(out.c_str());
}

}  // namespace

// Publish -> callback latency through the Hubot runtime and through the raw Fast DDS API,
// side by side in one run, in one process and between two processes.
//
//   hubot_latency_bench [--samples N] [--rounds R] [--rate HZ] [--markdown] [--security]
//
// Each configuration publishes N samples of hubot::msg::PoseStamped at the rate and
// measures, per sample, monotonic time at the callback minus time at publication.
// With --security the runtime runs unsecured and secured (DDS Security with the governance of
// `hubot security init`: authentication, access control, AES-GCM encryption) side by side instead.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "hubot/idl/stamp.hpp"
#include "hubot/msg/commonPubSubTypes.h"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/process.hpp"
#include "hubot/security/keystore.hpp"

namespace fdds = eprosima::fastdds::dds;
using hubot::msg::PoseStamped;

namespace {

std::uint64_t mono_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

int g_samples = 1000;
int g_rounds = 10;
double g_rate = 1000.0;
const int kWarmup = 200;
const char* kTopic = "bench/ping";

// ---------------------------------------------------------------------------- DDS Security
// Keys per domain (permissions name their domain): made by the parent before any round.
std::string g_keys_root;
std::string keys_path(int domain) { return g_keys_root + "/domain_" + std::to_string(domain); }
void make_keys(int domain) {
  hubot::security::Plan plan;
  plan.domain = domain;
  plan.grants = {{"both", {kTopic}, {kTopic}}, {"source", {kTopic}, {}}, {"sink", {}, {kTopic}}};
  hubot::security::init(keys_path(domain), plan);
}
hubot::SecurityOptions secured_as(int domain, const std::string& identity) {
  const auto f = hubot::security::identity_files(keys_path(domain), identity);
  return {identity, f.ca_certificate, f.certificate, f.private_key, f.governance, f.permissions,
          ""};
}

// ---------------------------------------------------------------------------- raw Fast DDS
struct RawSink : fdds::DataReaderListener {
  std::vector<std::uint64_t> latencies;
  std::atomic<int> count{0};
  void on_data_available(fdds::DataReader* r) override {
    PoseStamped s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      latencies.push_back(mono_ns() - hubot::stamp_ns(s.header()));
      count++;
    }
  }
};

struct RawNode {
  fdds::DomainParticipant* p = nullptr;
  fdds::Topic* topic = nullptr;
  explicit RawNode(int domain) {
    p = fdds::DomainParticipantFactory::get_instance()->create_participant(
        domain, fdds::PARTICIPANT_QOS_DEFAULT);
    fdds::TypeSupport type(new hubot::msg::PoseStampedPubSubType());
    type.register_type(p);
    topic = p->create_topic(kTopic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  ~RawNode() {
    p->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  }
  // The same QoS as the runtime's "sensor" profile.
  template <class Q>
  static void sensor(Q& q) {
    q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 10;
  }
  fdds::DataWriter* writer() {
    auto* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    auto q = pub->get_default_datawriter_qos();
    sensor(q);
    return pub->create_datawriter(topic, q);
  }
  fdds::DataReader* reader(RawSink* sink) {
    auto* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    auto q = sub->get_default_datareader_qos();
    sensor(q);
    return sub->create_datareader(topic, q, sink, fdds::StatusMask::data_available());
  }
};

void raw_publish(fdds::DataWriter* w, int n) {
  PoseStamped s;
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / g_rate));
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    next += period;
    std::this_thread::sleep_until(next);
    s.header().seq(static_cast<std::uint32_t>(i + 1));
    hubot::set_stamp(s.header(), mono_ns());
    w->write(&s);
  }
}

void wait_matched(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus st;
  for (int i = 0; i < 1000; ++i) {
    w->get_publication_matched_status(st);
    if (st.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
}

std::vector<std::uint64_t> raw_in_process(int domain) {
  RawNode node(domain);
  RawSink sink;
  sink.latencies.reserve(static_cast<std::size_t>(g_samples) + kWarmup);
  node.reader(&sink);
  auto* w = node.writer();
  wait_matched(w);
  raw_publish(w, g_samples + kWarmup);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  return sink.latencies;
}

int raw_sink_process(int domain, const std::string& file, int expect) {
  RawNode node(domain);
  RawSink sink;
  sink.latencies.reserve(static_cast<std::size_t>(expect));
  node.reader(&sink);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (sink.count.load() < expect && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::ofstream out(file);
  for (auto l : sink.latencies) out << l << "\n";
  return 0;
}

// ---------------------------------------------------------------------------- Hubot runtime
std::string graph_yaml(bool source, bool sink, const std::string& file, int expect) {
  std::string g = "graph: bench\n";
  if (!source) g += "external: [bench/ping]\n";
  g += "components:\n";
  if (source)
    g += "  - {name: source, type: bench_source, params: {rate: " + std::to_string(g_rate) +
         ", count: " + std::to_string(g_samples + kWarmup) + "}}\n";
  if (sink)
    g += "  - {name: sink, type: bench_sink, params: {report_file: " + file +
         ", expect: " + std::to_string(expect) + "}}\n";
  return g;
}

std::vector<std::uint64_t> read_file(const std::string& f) {
  std::vector<std::uint64_t> v;
  std::ifstream in(f);
  std::uint64_t x;
  while (in >> x) v.push_back(x);
  return v;
}

/// Runs the part of the bench graph named by source/sink for `seconds` of wall time.
void run_runtime(int domain, bool source, bool sink, const std::string& file, double seconds,
                 int expect = 0, bool secured = false) {
  const auto catalog = hubot::Catalog::load();
  const auto g =
      hubot::check_graph_text(graph_yaml(source, sink, file, expect), "bench.yaml", {}, catalog);
  if (!g.ok()) {
    for (const auto& p : g.problems) std::fprintf(stderr, "%s\n", p.str().c_str());
    std::exit(1);
  }
  hubot::ProcessOptions o{domain, hubot::ClockKind::kWall, "bench", {}, {}, {}, {}};
  if (secured)
    o.security = secured_as(domain, source && sink ? "both" : source ? "source" : "sink");
  hubot::Process p(o);
  for (const auto& c : g.components) p.add(c);
  p.start();
  p.run(std::chrono::nanoseconds(static_cast<std::int64_t>(seconds * 1e9)));
  p.stop();
}

double run_seconds() { return (g_samples + kWarmup) / g_rate; }

std::vector<std::uint64_t> runtime_in_process(int domain, bool secured = false) {
  const std::string file = "/tmp/hubot_bench_rt_" + std::to_string(getpid()) + ".txt";
  if (secured) make_keys(domain);
  run_runtime(domain, true, true, file, run_seconds() + 20.0, g_samples + kWarmup, secured);
  return read_file(file);
}

// ---------------------------------------------------------------------------- two processes
std::string self() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  buf[n > 0 ? n : 0] = 0;
  return buf;
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

std::vector<std::uint64_t> raw_two_processes(int domain) {
  const std::string file = "/tmp/hubot_bench_raw2_" + std::to_string(getpid()) + ".txt";
  const pid_t child = spawn({self(), "--role", "raw-sink", "--domain", std::to_string(domain),
                             "--file", file, "--expect", std::to_string(g_samples + kWarmup)});
  {
    RawNode node(domain);
    auto* w = node.writer();
    wait_matched(w);
    raw_publish(w, g_samples + kWarmup);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  int st;
  waitpid(child, &st, 0);
  return read_file(file);
}

std::vector<std::uint64_t> runtime_two_processes(int domain, bool secured = false) {
  const std::string file = "/tmp/hubot_bench_rt2_" + std::to_string(getpid()) + ".txt";
  std::vector<std::string> args = {self(),
                                   "--role",
                                   "runtime-sink",
                                   "--domain",
                                   std::to_string(domain),
                                   "--file",
                                   file,
                                   "--expect",
                                   std::to_string(g_samples + kWarmup)};
  if (secured) {
    make_keys(domain);
    args.insert(args.end(), {"--secured", g_keys_root});
  }
  // The sink runs a little longer than the source, to see its last samples.
  const pid_t child = spawn(args);
  run_runtime(domain, true, false, file, run_seconds() + 20.0, 0, secured);
  int st;
  waitpid(child, &st, 0);
  return read_file(file);
}

struct Stats {
  double p50_us = 0, p99_us = 0, max_us = 0;
  std::size_t n = 0;
};

Stats stats(std::vector<std::uint64_t> v) {
  Stats s;
  if (v.size() > static_cast<std::size_t>(kWarmup)) v.erase(v.begin(), v.begin() + kWarmup);
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.n = v.size();
  s.p50_us = static_cast<double>(v[v.size() / 2]) / 1e3;
  s.p99_us = static_cast<double>(v[std::min(v.size() - 1, v.size() * 99 / 100)]) / 1e3;
  s.max_us = static_cast<double>(v.back()) / 1e3;
  return s;
}

struct Acc {
  std::vector<double> p50, p99;
  std::size_t n = 0;
  void add(const Stats& s) {
    p50.push_back(s.p50_us);
    p99.push_back(s.p99_us);
    n += s.n;
  }
  static double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
};

/// The runtime unsecured and secured, alternating, in one process and between two.
int compare_security(int domain, bool one_process_only, bool markdown) {
  g_keys_root = "/tmp/hubot_bench_keys_" + std::to_string(getpid());
  std::printf(
      "publish -> callback latency of hubot::msg::PoseStamped (best effort) at %.0f Hz through the "
      "Hubot runtime, "
      "not secured and secured (DDS Security: PKI-DH, access control, AES-GCM; the governance of "
      "'hubot security "
      "init'); %d rounds of %d samples (after %d warm-up) per path, alternating; medians over the "
      "rounds\n\n",
      g_rate, g_rounds, g_samples, kWarmup);
  Acc plain1, sec1, plain2, sec2;
  int d = domain;
  for (int r = 0; r < g_rounds; ++r) {
    const bool first = r % 2 == 0;
    for (int k = 0; k < 2; ++k) {
      const bool secured = (k == 0) != first;
      (secured ? sec1 : plain1).add(stats(runtime_in_process(d++, secured)));
      if (!one_process_only)
        (secured ? sec2 : plain2).add(stats(runtime_two_processes(d++, secured)));
    }
    std::fprintf(stderr, "round %d/%d done\n", r + 1, g_rounds);
    if (d > 228) d = domain;
  }
  std::error_code ignored;
  std::filesystem::remove_all(g_keys_root, ignored);
  if (markdown) {
    std::printf(
        "| path | not secured p50 / p99 [us] | secured p50 / p99 [us] | ratio p50 | ratio p99 | "
        "samples |\n");
    std::printf("|---|---|---|---|---|---|\n");
  }
  const std::pair<const char*, std::pair<Acc*, Acc*>> rows[] = {
      {"one process", {&plain1, &sec1}}, {"two processes", {&plain2, &sec2}}};
  for (const auto& [where, accs] : rows) {
    const auto& [a, b] = accs;
    if (a->p50.empty()) continue;
    const double a50 = Acc::median(a->p50), a99 = Acc::median(a->p99), b50 = Acc::median(b->p50),
                 b99 = Acc::median(b->p99);
    if (markdown)
      std::printf("| %s | %.1f / %.1f | %.1f / %.1f | %.2f | %.2f | %zu / %zu |\n", where, a50, a99,
                  b50, b99, b50 / a50, b99 / a99, a->n, b->n);
    else
      std::printf(
          "%-14s not secured  p50 %7.1f us  p99 %7.1f us  (n=%zu)\n"
          "%-14s secured      p50 %7.1f us  p99 %7.1f us  (n=%zu)  ratio p50 %.2f  p99 %.2f\n",
          where, a50, a99, a->n, "", b50, b99, b->n, b50 / a50, b99 / a99);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  setenv("HUBOT_COMPONENT_PATH", HUBOT_BENCH_COMPONENT_DIR, 0);
  setenv("HUBOT_LOG_LEVEL", "warn", 0);
  std::string role, file;
  int domain = 42, expect = 0;
  bool markdown = false;
  bool one_process_only = false;
  bool security = false, secured_child = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--role")
      role = next();
    else if (a == "--domain")
      domain = std::stoi(next());
    else if (a == "--file")
      file = next();
    else if (a == "--expect")
      expect = std::stoi(next());
    else if (a == "--samples")
      g_samples = std::stoi(next());
    else if (a == "--rate")
      g_rate = std::stod(next());
    else if (a == "--rounds")
      g_rounds = std::stoi(next());
    else if (a == "--markdown")
      markdown = true;
    else if (a == "--one-process")
      one_process_only = true;
    else if (a == "--security")
      security = true;
    else if (a == "--secured") {  // a child of a --security run: its keys' root
      secured_child = true;
      g_keys_root = next();
    } else {
      std::fprintf(stderr,
                   "usage: hubot_latency_bench [--samples N] [--rounds R] [--rate HZ] [--domain D] "
                   "[--one-process] [--markdown] [--security]\n");
      return 2;
    }
  }
  if (role == "raw-sink") return raw_sink_process(domain, file, expect);
  if (role == "raw-source") {
    RawNode node(domain);
    auto* w = node.writer();
    wait_matched(w);
    raw_publish(w, g_samples + kWarmup);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    return 0;
  }
  if (role == "runtime-source") {
    run_runtime(domain, true, false, "", run_seconds() + 60.0);
    return 0;
  }
  if (role == "runtime-sink") {
    run_runtime(domain, false, true, file, (expect / g_rate) + 15.0, expect, secured_child);
    return 0;
  }
  if (security) return compare_security(domain, one_process_only, markdown);

  std::printf(
      "publish -> callback latency of hubot::msg::PoseStamped (best effort) at %.0f Hz; "
      "%d rounds of %d samples (after %d warm-up) per path, raw and runtime alternating; "
      "figures are medians over the rounds\n\n",
      g_rate, g_rounds, g_samples, kWarmup);
  Acc raw1, rt1, raw2, rt2;
  int d = domain;
  for (int r = 0; r < g_rounds; ++r) {
    // Alternate which goes first, so neither always meets a warmer machine.
    if (r % 2 == 0) {
      raw1.add(stats(raw_in_process(d++)));
      rt1.add(stats(runtime_in_process(d++)));
      if (!one_process_only) {
        raw2.add(stats(raw_two_processes(d++)));
        rt2.add(stats(runtime_two_processes(d++)));
      }
    } else {
      rt1.add(stats(runtime_in_process(d++)));
      raw1.add(stats(raw_in_process(d++)));
      if (!one_process_only) {
        rt2.add(stats(runtime_two_processes(d++)));
        raw2.add(stats(raw_two_processes(d++)));
      }
    }
    std::fprintf(stderr, "round %d/%d done\n", r + 1, g_rounds);
    if (d > 228) d = domain;
  }
  struct Row {
    const char* where;
    Acc* raw;
    Acc* hubot;
  };
  const Row rows[] = {{"one process", &raw1, &rt1}, {"two processes", &raw2, &rt2}};
  if (markdown) {
    std::printf(
        "| path | raw Fast DDS p50 / p99 [us] | Hubot runtime p50 / p99 [us] | ratio p50 | ratio "
        "p99 | samples raw / hubot |\n");
    std::printf("|---|---|---|---|---|---|\n");
  }
  for (const auto& r : rows) {
    if (r.raw->p50.empty()) continue;
    const double a50 = Acc::median(r.raw->p50), a99 = Acc::median(r.raw->p99);
    const double b50 = Acc::median(r.hubot->p50), b99 = Acc::median(r.hubot->p99);
    if (markdown)
      std::printf("| %s | %.1f / %.1f | %.1f / %.1f | %.2f | %.2f | %zu / %zu |\n", r.where, a50,
                  a99, b50, b99, b50 / a50, b99 / a99, r.raw->n, r.hubot->n);
    else
      std::printf(
          "%-14s raw Fast DDS   p50 %7.1f us  p99 %7.1f us  (n=%zu)\n"
          "%-14s Hubot runtime  p50 %7.1f us  p99 %7.1f us  (n=%zu)  ratio p50 %.2f  p99 %.2f\n",
          r.where, a50, a99, r.raw->n, "", b50, b99, r.hubot->n, b50 / a50, b99 / a99);
  }
  return 0;
}

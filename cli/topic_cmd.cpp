// hubot topic list | echo | hz | pub: any registered type, through the type-driven codec.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "commands.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/stamp.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/process.hpp"
#include "inbox.hpp"

namespace hubot::cli {

namespace {

using Clock = std::chrono::steady_clock;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9));
}

/// Reader QoS that matches every discovered writer of the topic and gets latched samples;
/// with no writer known yet, the weakest request, which every writer serves.
QosProfile reader_qos_for(const DdsSession& s, const std::string& topic) {
  QosProfile q;
  q.reliability = QosProfile::Reliability::kReliable;
  q.durability = QosProfile::Durability::kTransientLocal;
  q.depth = 1000;
  bool any = false;
  for (const auto& e : s.discovered()) any = any || (e.writer && e.topic == topic);
  if (!any) {
    q.reliability = QosProfile::Reliability::kBestEffort;
    q.durability = QosProfile::Durability::kVolatile;
  }
  for (const auto& e : s.discovered()) {
    if (!e.writer || e.topic != topic) continue;
    if (e.qos.reliability == QosProfile::Reliability::kBestEffort)
      q.reliability = QosProfile::Reliability::kBestEffort;
    if (e.qos.durability == QosProfile::Durability::kVolatile)
      q.durability = QosProfile::Durability::kVolatile;
  }
  return q;
}

}  // namespace

std::unique_ptr<DdsSession> tool_session(const TopicOptions& o) {
  const auto security = tool_security(o.security.keys, o.security.identity, o.domain);
  if (!security) return nullptr;
  return std::make_unique<DdsSession>(o.domain, "hubot-cli", false,
                                      NetworkOptions::from_environment(), *security);
}

namespace {

struct Subscribed {
  std::unique_ptr<DdsSession> session;
  std::unique_ptr<DdsReader> reader;
  std::shared_ptr<Inbox> inbox = std::make_shared<Inbox>();
  std::string type;
};

/// Finds the topic's type by discovery (unless given) and subscribes to it raw.
std::optional<Subscribed> subscribe(const TopicOptions& o, const std::string& topic,
                                    std::string type, double discovery_s) {
  Subscribed s;
  s.session = tool_session(o);
  if (!s.session) return std::nullopt;
  // Wait for a writer even when the type is given, so the reader's QoS can match it.
  // A graph on the simulated clock keeps its topics to itself: once discovery has had a second,
  // say so rather than time out.
  const auto closed_world = [&]() -> std::optional<std::string> {
    for (const auto& world : s.session->closed_worlds())
      if (std::find(world.topics.begin(), world.topics.end(), topic) != world.topics.end())
        return world.graph;
    return std::nullopt;
  };
  const auto give_up = Clock::now() + seconds(discovery_s);
  std::optional<DiscoveredEndpoint> w;
  for (int slice = 0; !w && Clock::now() < give_up; ++slice) {
    w = s.session->wait_for_writer(
        topic, std::min<Clock::duration>(std::chrono::milliseconds(500), give_up - Clock::now()));
    if (const auto graph = w || slice < 1 ? std::nullopt : closed_world()) {
      std::cerr
          << "hubot: topic '" << topic << "' belongs to graph '" << *graph << "' on domain "
          << o.domain
          << ", which runs on the simulated clock: a closed world that other processes cannot hear "
             "(launch it with CLOCK=wall, or record it with the graph's recorder)\n";
      return std::nullopt;
    }
  }
  if (type.empty()) {
    if (!w) {
      std::cerr << "hubot: no publisher of topic '" << topic << "' on domain " << o.domain
                << " within " << discovery_s << " s (give --type to wait for one)\n";
      return std::nullopt;
    }
    type = w->type;
  }
  if (!find_type(type)) {
    std::cerr << "hubot: topic '" << topic << "' has type '" << type
              << "', which is not a registered Hubot type (see 'hubot type list')\n";
    return std::nullopt;
  }
  s.type = type;
  auto inbox = s.inbox;
  s.reader = s.session->create_reader(topic, type, reader_qos_for(*s.session, topic),
                                      [inbox] { inbox->notify(); });
  return s;
}

/// `stamp: now` anywhere in the value becomes the current time, as `ros2 topic pub` does.
void stamp_now(YAML::Node node) {
  if (node.IsMap()) {
    for (auto kv : node) {
      if (kv.first.as<std::string>() == "stamp" && kv.second.IsScalar() &&
          kv.second.Scalar() == "now") {
        const msg::Time t = to_time(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
        YAML::Node v;
        v["sec"] = t.sec();
        v["nsec"] = t.nsec();
        kv.second = v;
      } else {
        stamp_now(kv.second);
      }
    }
  } else if (node.IsSequence()) {
    for (auto e : node) stamp_now(e);
  }
}

}  // namespace

/// Waits until the picture discovery gives stops changing: a participant whose first
/// announcements this one missed is heard again only at its next periodic announcement (3 s by
/// default), and its endpoints come after it; a loaded machine takes longer still. After
/// `first_s`, waits while the picture changes (unchanged for `quiet_s`: done), and while it is
/// empty if `until_something`, for `at_most_s` more at most.
void settle_discovery(DdsSession& session, double first_s, double quiet_s, double at_most_s,
                      bool until_something) {
  std::this_thread::sleep_for(seconds(first_s));
  std::size_t seen = session.discovered().size();
  const auto settle_until = Clock::now() + seconds(at_most_s);
  auto quiet_since = Clock::now();
  while (Clock::now() < settle_until &&
         (Clock::now() - quiet_since < seconds(quiet_s) || (until_something && seen == 0))) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::size_t now_seen = session.discovered().size();
    if (now_seen != seen) {
      seen = now_seen;
      quiet_since = Clock::now();
    }
  }
}

std::vector<std::string> live_topics(const TopicOptions& o) {
  const auto tool = tool_session(o);
  if (!tool) return {};
  // A shell waits on this: short when the graph answers at once, longer only when it is slow to.
  settle_discovery(*tool, 0.2, 1.0, o.wait_s, true);
  std::set<std::string> topics;
  for (const auto& e : tool->discovered()) topics.insert(e.topic);
  return {topics.begin(), topics.end()};
}

int topic_list(const TopicOptions& o, bool show_types, bool verbose) {
  const auto tool = tool_session(o);
  if (!tool) return 2;
  DdsSession& session = *tool;
  settle_discovery(session, o.wait_s, 1.0, 4.0, false);
  struct Info {
    std::set<std::string> types;
    int writers = 0, readers = 0;
  };
  std::map<std::string, Info> topics;
  for (const auto& e : session.discovered()) {
    auto& i = topics[e.topic];
    i.types.insert(e.type);
    (e.writer ? i.writers : i.readers)++;
  }
  for (const auto& [name, i] : topics) {
    std::cout << name;
    if (show_types || verbose) {
      std::string t;
      for (const auto& x : i.types) t += (t.empty() ? "" : ", ") + x;
      std::cout << " [" << t << "]";
    }
    if (verbose) std::cout << " publishers: " << i.writers << " subscribers: " << i.readers;
    std::cout << "\n";
  }
  return 0;
}

int topic_echo(const TopicOptions& o, const std::string& topic, const std::string& type_name,
               std::optional<int> count, std::optional<double> timeout_s) {
  std::string type;
  if (!type_name.empty()) {
    const TypeInfo* t = named_type(type_name);
    if (!t) return 2;
    type = t->name;
  }
  install_stop_signals();
  const auto start = Clock::now();
  const auto until = timeout_s ? start + seconds(*timeout_s) : Clock::time_point::max();
  auto s = subscribe(o, topic, type, timeout_s.value_or(5.0));
  if (!s) return 1;
  const auto& lib = type_library();
  int received = 0;
  std::vector<std::uint8_t> payload;
  SampleInfo info;
  while (!stop_signal().load() && Clock::now() < until && (!count || received < *count)) {
    s->inbox->wait(until);
    while (s->reader->take_raw(payload, info) && (!count || received < *count)) {
      try {
        const YAML::Node v = cdr::decode(lib, s->type, payload.data(), payload.size());
        YAML::Emitter out;
        out << v;
        std::cout << out.c_str() << "\n---\n" << std::flush;
      } catch (const cdr::CodecError& e) {
        std::cerr << "hubot: undecodable sample on '" << topic << "': " << e.what() << "\n";
      }
      ++received;
    }
  }
  if (count && received < *count) {
    std::cerr << "hubot: received " << received << " of " << *count << " samples on '" << topic
              << "'\n";
    return 1;
  }
  if (received == 0) {
    std::cerr << "hubot: no sample on '" << topic << "'\n";
    return 1;
  }
  return 0;
}

namespace {

/// Takes each sample of `s` as it comes, until `until` or a signal, handing it to `sample`;
/// calls `print` once a second. 1 (and says so) if no sample came.
/// One sample's arrival: seconds since measuring began, and its size.
struct Arrival {
  double t;
  std::size_t bytes;
};

/// Subscribes to `topic`, then for `duration_s` (or until stopped) keeps its last `window`
/// arrivals and once a second prints what `print` makes of them ("no new samples" with fewer
/// than two). Discovery comes first (up to 10 s; it ends as soon as the writer is seen), so a
/// short duration is not eaten by a slow discovery. 1 if nothing came.
int measure(const TopicOptions& o, const std::string& topic, int window,
            std::optional<double> duration_s,
            const std::function<void(const std::deque<Arrival>&)>& print) {
  install_stop_signals();
  auto s = subscribe(o, topic, "", 10.0);
  if (!s) return 1;
  const auto start = Clock::now();
  const auto until = duration_s ? start + seconds(*duration_s) : Clock::time_point::max();
  std::deque<Arrival> arrivals;
  std::vector<std::uint8_t> payload;
  SampleInfo info;
  auto next_print = Clock::now() + std::chrono::seconds(1);
  std::uint64_t total = 0;
  while (!stop_signal().load() && Clock::now() < until) {
    s->inbox->wait(std::min(until, next_print));
    while (s->reader->take_raw(payload, info)) {
      arrivals.push_back(
          {std::chrono::duration<double>(Clock::now() - start).count(), payload.size()});
      if (arrivals.size() > static_cast<std::size_t>(window)) arrivals.pop_front();
      ++total;
    }
    if (Clock::now() >= next_print) {
      if (arrivals.size() < 2)
        std::cout << "no new samples\n" << std::flush;
      else
        print(arrivals);
      std::fflush(stdout);
      next_print += std::chrono::seconds(1);
    }
  }
  if (total == 0) {
    std::cerr << "hubot: no sample on '" << topic << "'\n";
    return 1;
  }
  return 0;
}

}  // namespace

int topic_hz(const TopicOptions& o, const std::string& topic, int window,
             std::optional<double> duration_s) {
  return measure(o, topic, window, duration_s, [](const std::deque<Arrival>& arrivals) {
    std::vector<double> d;
    for (std::size_t i = 1; i < arrivals.size(); ++i)
      d.push_back(arrivals[i].t - arrivals[i - 1].t);
    double mean = 0;
    for (double x : d) mean += x;
    mean /= static_cast<double>(d.size());
    double var = 0;
    for (double x : d) var += (x - mean) * (x - mean);
    var /= static_cast<double>(d.size());
    std::printf("average rate: %.3f\n\tmin: %.6fs max: %.6fs std dev: %.6fs window: %zu\n",
                1.0 / mean, *std::min_element(d.begin(), d.end()),
                *std::max_element(d.begin(), d.end()), std::sqrt(var), arrivals.size());
  });
}

namespace {

/// What discovery tells of an endpoint's QoS (its history is its own affair).
std::string announced_qos(const QosProfile& q) {
  std::string s = q.reliability == QosProfile::Reliability::kReliable ? "reliable" : "best_effort";
  s += q.durability == QosProfile::Durability::kTransientLocal ? ", transient_local" : ", volatile";
  if (q.deadline.count() > 0)
    s += ", deadline " + std::to_string(q.deadline.count() / 1000000) + " ms";
  return s;
}

std::string participant_text(const DiscoveredEndpoint& e) {
  char id[32];
  std::snprintf(id, sizeof id, "%016llx", static_cast<unsigned long long>(e.participant));
  return (e.participant_name.empty() ? std::string("(unnamed)") : "'" + e.participant_name + "'") +
         " " + id;
}

}  // namespace

int topic_info(const TopicOptions& o, const std::string& topic, bool verbose) {
  const auto tool = tool_session(o);
  if (!tool) return 2;
  settle_discovery(*tool, o.wait_s, 1.0, 4.0, false);
  std::vector<DiscoveredEndpoint> writers, readers;
  for (auto& e : tool->discovered())
    if (e.topic == topic && e.participant != tool->participant_id())
      (e.writer ? writers : readers).push_back(e);
  if (writers.empty() && readers.empty()) {
    for (const auto& world : tool->closed_worlds())
      if (std::find(world.topics.begin(), world.topics.end(), topic) != world.topics.end()) {
        std::cerr << "hubot: topic '" << topic << "' belongs to graph '" << world.graph
                  << "', which runs on the simulated clock: a closed world that other processes "
                     "cannot hear\n";
        return 1;
      }
    std::cerr << "hubot: no publisher or subscriber of topic '" << topic << "' on domain "
              << o.domain << "\n";
    return 1;
  }
  std::set<std::string> types;
  for (const auto* v : {&writers, &readers})
    for (const auto& e : *v) types.insert(e.type);
  std::string t;
  for (const auto& x : types) t += (t.empty() ? "" : ", ") + x;
  std::cout << "Type: " << t << "\nPublisher count: " << writers.size()
            << "\nSubscription count: " << readers.size() << "\n";
  if (!verbose) return 0;
  for (const auto& w : writers)
    std::cout << "\nPublisher: " << w.identity << "\n  participant: " << participant_text(w)
              << "\n  type: " << w.type << "\n  QoS: " << announced_qos(w.qos) << "\n";
  for (const auto& r : readers) {
    std::cout << "\nSubscriber:\n  participant: " << participant_text(r) << "\n  type: " << r.type
              << "\n  QoS: " << announced_qos(r.qos) << "\n";
    for (const auto& w : writers) {
      std::optional<std::string> why;
      if (w.type != r.type)
        why = "type " + w.type + " is not " + r.type;
      else
        why = qos_incompatibility(w.qos, r.qos);
      std::cout << "  " << (why ? "incompatible with " : "matched with ") << w.identity
                << (why ? ": " + *why : "") << "\n";
    }
  }
  return 0;
}

int topic_bw(const TopicOptions& o, const std::string& topic, int window,
             std::optional<double> duration_s) {
  auto text = [](double b) {
    char buf[32];
    if (b >= 1e6)
      std::snprintf(buf, sizeof buf, "%.2f MB", b / 1e6);
    else if (b >= 1e3)
      std::snprintf(buf, sizeof buf, "%.2f KB", b / 1e3);
    else
      std::snprintf(buf, sizeof buf, "%.0f B", b);
    return std::string(buf);
  };
  return measure(o, topic, window, duration_s, [&](const std::deque<Arrival>& arrivals) {
    double sum = 0, low = 1e300, high = 0;
    for (const auto& a : arrivals) {
      sum += static_cast<double>(a.bytes);
      low = std::min(low, static_cast<double>(a.bytes));
      high = std::max(high, static_cast<double>(a.bytes));
    }
    // The bytes after the first arrival, over the time they took.
    const double span = arrivals.back().t - arrivals.front().t;
    const double rate = span > 0 ? (sum - static_cast<double>(arrivals.front().bytes)) / span : 0;
    std::printf("%s/s from %zu messages\n\tMessage size mean: %s min: %s max: %s\n",
                text(rate).c_str(), arrivals.size(),
                text(sum / static_cast<double>(arrivals.size())).c_str(), text(low).c_str(),
                text(high).c_str());
  });
}

int topic_pub(const TopicOptions& o, const std::string& topic, const std::string& type_name,
              const std::string& yaml, const PublishPlan& plan) {
  const TypeInfo* info = named_type(type_name);
  if (!info) return 2;
  const std::string type = info->name;
  YAML::Node value;
  try {
    value = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    std::cerr << "hubot: VALUES: YAML syntax error at line " << e.mark.line + 1 << ", column "
              << e.mark.column + 1 << ": " << e.msg << "\n";
    return 2;
  }
  stamp_now(value);
  std::vector<std::uint8_t> payload;
  try {
    payload = cdr::encode(type_library(), type, value);
  } catch (const cdr::CodecError& e) {
    std::cerr << "hubot: VALUES: " << e.what() << "\n";
    return 2;
  }
  QosProfile qos;
  const auto tool = tool_session(o);
  if (!tool) return 2;
  DdsSession& session = *tool;
  if (plan.qos == "auto") {
    // Strong enough for any reader: reliable, latched, and the tightest deadline asked for.
    qos.durability = QosProfile::Durability::kTransientLocal;
    qos.depth = 1;
    const auto wait_until = Clock::now() + std::chrono::milliseconds(1500);
    while (Clock::now() < wait_until) {
      bool any = false;
      for (const auto& e : session.discovered()) any = any || (!e.writer && e.topic == topic);
      if (any) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (const auto& e : session.discovered())
      if (!e.writer && e.topic == topic && e.qos.deadline.count() > 0 &&
          (qos.deadline.count() == 0 || e.qos.deadline < qos.deadline))
        qos.deadline = e.qos.deadline;
  } else {
    const auto& profiles = builtin_qos_profiles();
    auto it = profiles.find(plan.qos);
    if (it == profiles.end()) {
      std::cerr << "hubot: unknown QoS profile '" << plan.qos
                << "' (auto, sensor, command, latched, default)\n";
      return 2;
    }
    qos = it->second;
  }
  auto writer = session.create_writer(topic, type, qos,
                                      "hubot topic pub (pid " + std::to_string(getpid()) + ")");
  install_stop_signals();
  const int wanted = plan.wait_matching.value_or(1);
  const int wait_s =
      plan.wait_matching ? 10 : 2;  // -w fails after 10 s; without it, 2 s for the first
  const auto match_until = Clock::now() + std::chrono::seconds(wait_s);
  while (writer->matched_readers() < wanted && Clock::now() < match_until && !stop_signal().load())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (plan.wait_matching && writer->matched_readers() < wanted) {
    std::cerr << "hubot: '" << topic << "': " << writer->matched_readers() << " of the " << wanted
              << " subscribers asked for (-w) matched"
              << (stop_signal().load() ? " before the stop"
                                       : " within " + std::to_string(wait_s) + " s")
              << "; nothing published\n";
    return 1;
  }
  const int n = plan.count.value_or(plan.rate_hz ? -1 : 1);
  const auto period = plan.rate_hz ? seconds(1.0 / *plan.rate_hz) : std::chrono::nanoseconds(0);
  auto next = Clock::now();
  int sent = 0;
  while (!stop_signal().load() && (n < 0 || sent < n)) {
    if (!writer->write_raw(payload)) {
      std::cerr << "hubot: DDS refused the sample on '" << topic << "'\n";
      return 1;
    }
    ++sent;
    if (n >= 0 && sent >= n) break;
    next += period;
    std::this_thread::sleep_until(next);
  }
  writer->wait_for_acknowledgments(std::chrono::seconds(2));
  std::cerr << "hubot: published " << sent << " sample" << (sent == 1 ? "" : "s") << " on '"
            << topic << "' (" << writer->matched_readers() << " subscribers)\n";
  return 0;
}

}  // namespace hubot::cli

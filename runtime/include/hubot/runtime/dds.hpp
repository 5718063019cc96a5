// The process's one DDS participant, and readers/writers that carry either a generated
// message class or the raw serialized payload (for the recorder and the CLI).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hubot/runtime/component.hpp"
#include "hubot/runtime/qos.hpp"

namespace hubot {

/// A writer's or reader's view of a topic, as seen by discovery.
struct DiscoveredEndpoint {
  std::string topic;
  std::string type;
  bool writer = false;
  QosProfile qos;
  std::uint64_t participant = 0;
  std::string participant_name;  ///< as its participant announces it (a Hubot process: its process
                                 ///< name); may be empty
  std::string identity;  ///< a writer's announced identity (WriterIdentity); empty for readers
};

/// A writer of a topic and who it says it is: the identity a Hubot writer announces in its
/// DDS user data ("<graph>/<component>", "hubot topic pub (pid 12)"), or, for a writer of
/// another DDS application, its participant.
struct WriterIdentity {
  std::uint64_t id = 0;  ///< SampleInfo::writer_id of its samples
  std::string identity;
};

/// A graph on the simulated clock that another participant on the domain runs: its topics
/// never leave its process (DdsSession's closed world), but it says that it is there.
struct ClosedWorld {
  std::string graph;  ///< "<graph>/<process>"
  std::vector<std::string> topics;
};

class DdsReader {
 public:
  virtual ~DdsReader() = default;
  /// Takes the next sample into a message object of the reader's type; false if none.
  virtual bool take(void* sample, SampleInfo& info) = 0;
  /// Takes the next sample as its serialized payload (with encapsulation header).
  virtual bool take_raw(std::vector<std::uint8_t>& payload, SampleInfo& info) = 0;
  virtual int matched_writers() const = 0;
  /// Samples DDS reported lost (best-effort gaps, history overflow).
  virtual std::uint64_t lost_samples() const = 0;
};

class DdsWriter : public detail::Writer {
 public:
  virtual bool write_raw(std::span<const std::uint8_t> payload) = 0;
  /// Fault injection: writes a sample that the readers of this process never take, as if
  /// lost on the way; they see a gap in this writer's sequence numbers.
  virtual bool write_raw_lost(std::span<const std::uint8_t> payload) = 0;
  /// Waits until reliable readers have every sample; false on timeout.
  virtual bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) = 0;
  /// SampleInfo::writer_id of its samples.
  virtual std::uint64_t id() const = 0;
};

/// Where a participant's traffic goes and how it finds the others. The default: every
/// interface, multicast discovery. Shared memory between processes of one host either way.
struct NetworkOptions {
  /// This host's IPv4 address: UDP only through its interface (the rig's network); empty: every
  /// interface.
  std::string address;
  struct Server {
    std::string address;
    int port = 11811;
    int id = 0;  ///< `fastdds discovery -i ID`: the server's GUID prefix
  };
  /// Discovery through this Fast DDS discovery server instead of multicast.
  std::optional<Server> discovery_server;
  /// A tool (topic list, echo): told of every endpoint the server knows (a super client),
  /// not only of those matching its own.
  bool observer = false;
  /// This participant is the discovery server (at `discovery_server`).
  bool serve = false;

  /// `ROS_DISCOVERY_SERVER` (ADDRESS[:PORT], the ROS 2 convention), for tools; empty options
  /// when unset. Throws std::invalid_argument naming the variable on a malformed value.
  static NetworkOptions from_environment();
};

/// DDS Security for a participant (docs/security.md): the files of one identity, as
/// `hubot security init` writes them. Empty: an unsecured participant.
struct SecurityOptions {
  std::string identity;        ///< its name ("console.control"), for messages
  std::string ca_certificate;  ///< the identity authority (and the permissions', unless given)
  std::string certificate, private_key;
  std::string governance, permissions;  ///< signed (.p7s)
  std::string permissions_ca;  ///< the authority that signs the documents; empty: ca_certificate
  bool enabled() const { return !certificate.empty(); }
};

/// Why this build's Fast DDS cannot secure discovery through a discovery server (empty if it
/// can): secure discovery servers came with Fast DDS 2.10; 2.9 asserts, or its clients never meet.
std::string secure_discovery_server_unsupported();

class DdsSession {
 public:
  /// `local_only`: its endpoints match only each other, through an in-process bus that hands
  /// each sample to the readers inside write() (a graph on the simulated clock is a closed
  /// world: another process on the domain neither reaches it nor hears it).
  /// With `security` enabled the participant authenticates, is access-controlled and
  /// encrypts; if Fast DDS refuses its files the constructor throws, never falling back to
  /// an unsecured participant.
  DdsSession(int domain, const std::string& participant_name, bool local_only = false,
             const NetworkOptions& network = {}, const SecurityOptions& security = {});
  ~DdsSession();
  DdsSession(const DdsSession&) = delete;
  DdsSession& operator=(const DdsSession&) = delete;

  int domain() const;
  /// A local_only session stamps its samples' source_time with this clock (the graph's).
  void use_clock(std::function<std::int64_t()> now_ns);
  /// This participant, as DiscoveredEndpoint::participant names it.
  std::uint64_t participant_id() const;

  /// Type names need not be registered types for raw use; typed use needs the registry.
  /// `identity` is announced with the writer (its DDS user data); empty: the participant's name.
  std::shared_ptr<DdsWriter> create_writer(const std::string& topic, const std::string& type,
                                           const QosProfile& qos, const std::string& identity = {});
  /// `on_data` is called from DDS threads (or inside write() for local writers).
  std::unique_ptr<DdsReader> create_reader(const std::string& topic, const std::string& type,
                                           const QosProfile& qos, std::function<void()> on_data);

  /// A closed world says it is there: its participant announces the graph and its topics (in
  /// its DDS user data), so that a tool pointed at one of them can say why it hears nothing.
  void announce_closed_world(const std::string& graph, const std::vector<std::string>& topics);
  /// The closed worlds other participants on the domain announce.
  std::vector<ClosedWorld> closed_worlds() const;

  /// Endpoints seen so far (Fast DDS reports this participant's own too: see participant_id()).
  std::vector<DiscoveredEndpoint> discovered() const;
  /// Waits up to `timeout` for a writer on `topic`; returns its endpoint.
  std::optional<DiscoveredEndpoint> wait_for_writer(const std::string& topic,
                                                    std::chrono::nanoseconds timeout) const;

  /// `reader` takes the samples of `writer` (both of this session) from elsewhere — the
  /// runtime's dataflow thread hands them over itself: the session no longer delivers them to it,
  /// while the two still count each other as matched. False, and nothing changes, if the session
  /// has no in-process bus (HUBOT_IN_PROCESS_BUS=0, HUBOT_SIM_THROUGH_DDS=1).
  bool bypass(DdsWriter& writer, DdsReader& reader);

  /// The writers of `topic` now alive, this participant's and others', in the order they appeared.
  std::vector<WriterIdentity> writers_of(const std::string& topic) const;
  /// Called (from a DDS thread, or the thread creating or deleting a local writer) with the
  /// topic whenever a writer of it appears or goes. One callback; nullptr removes it.
  void on_writers_changed(std::function<void(const std::string& topic)> callback);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hubot

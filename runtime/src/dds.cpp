// The process's DDS participant: its topics, writers and readers (each through the one type
// support, dds_type.hpp), what it discovers and the single-writer rule's identities. QoS mapping:
// dds_qos.hpp; discovery and security: dds_network.cpp.
#include "hubot/runtime/dds.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/config.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <set>
#include <span>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "dds_network.hpp"
#include "dds_qos.hpp"
#include "dds_type.hpp"
#include "hubot/idl/types.hpp"
#include "local_bus.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

namespace hubot {

using namespace dds_detail;

struct DdsSession::Impl : public fdds::DomainParticipantListener {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::mutex mutex;  // topics, types, discovery
  mutable std::mutex discovery_mutex;
  mutable std::condition_variable discovery_cv;
  std::map<std::string, fdds::Topic*> topics;
  std::map<std::string, fdds::TypeSupport> types;
  std::map<std::uint64_t, DiscoveredEndpoint> endpoints;  // by endpoint guid
  // Samples written to be lost (fault injection): writer id and sequence number. Every take
  // asks; without fault injection the answer is one relaxed load, no lock.
  std::mutex lost_mutex;
  std::set<std::pair<std::uint64_t, std::uint64_t>> lost;
  std::atomic<bool> any_lost{false};
  void mark_lost(std::uint64_t writer, std::uint64_t seq) {
    std::lock_guard<std::mutex> lock(lost_mutex);
    lost.insert({writer, seq});
    any_lost.store(true, std::memory_order_release);
  }
  bool is_lost(std::uint64_t writer, std::uint64_t seq) {
    if (!any_lost.load(std::memory_order_acquire)) return false;
    std::lock_guard<std::mutex> lock(lost_mutex);
    return lost.erase({writer, seq}) > 0;
  }

  // Writers by id, local and remote, with the identity they announce.
  struct KnownWriter {
    std::string topic;
    std::string identity;
    bool local = false;
    std::uint64_t order = 0;
  };
  std::map<std::uint64_t, KnownWriter> writers;  // under discovery_mutex
  bool local_only = false;
  // The in-process bus: a closed world's only one (local_only); on the wall clock, the bus of the
  // process's own readers and writers, each also a DDS endpoint for the other processes.
  std::unique_ptr<local::Bus> bus;
  bool closed() const { return local_only && bus; }
  frtps::GuidPrefix_t prefix;  // this participant's
  int domain = 0;
  std::string secured_as;  // the identity, when secured
  std::uint64_t writer_order = 0;
  std::mutex changed_mutex;  // held while the callback runs, so removing it waits for it
  std::function<void(const std::string&)> writers_changed;

  void writer_seen(std::uint64_t id, const std::string& topic, std::string identity, bool local,
                   bool alive) {
    {
      std::lock_guard<std::mutex> lock(discovery_mutex);
      auto it = writers.find(id);
      if (!alive) {
        if (it == writers.end() || (it->second.local && !local)) return;
        writers.erase(it);
      } else if (it == writers.end()) {
        writers.emplace(id, KnownWriter{topic, std::move(identity), local, ++writer_order});
      } else {
        if (!it->second.local) it->second.identity = std::move(identity);
        return;  // already known (a QoS change, or the announcement of a local writer)
      }
    }
    std::lock_guard<std::mutex> lock(changed_mutex);
    if (writers_changed) writers_changed(topic);
  }

  std::map<std::uint64_t, ClosedWorld> closed_worlds;      // by participant, under discovery_mutex
  std::map<std::uint64_t, std::string> participant_names;  // by participant, under discovery_mutex

  void on_participant_discovery(fdds::DomainParticipant*,
                                frtps::ParticipantDiscoveryInfo&& info) override {
    const std::uint64_t id = hash_prefix(info.info.m_guid.guidPrefix);
    const auto& data = info.info.m_userData.data_vec();
    const std::string text(data.begin(), data.end());
    const bool gone = info.status == frtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
                      info.status == frtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT;
    std::lock_guard<std::mutex> lock(discovery_mutex);
    if (gone)
      participant_names.erase(id);
    else
      participant_names[id] = info.info.m_participantName.to_string();
    if (gone || text.rfind(kClosedWorld, 0) != 0) {
      closed_worlds.erase(id);
      return;
    }
    ClosedWorld w;
    std::istringstream lines(text.substr(std::strlen(kClosedWorld)));
    std::getline(lines, w.graph);
    for (std::string t; std::getline(lines, t);)
      if (!t.empty()) w.topics.push_back(t);
    closed_worlds[id] = std::move(w);
  }

  void on_publisher_discovery(fdds::DomainParticipant*,
                              frtps::WriterDiscoveryInfo&& info) override {
    const bool alive = info.status == frtps::WriterDiscoveryInfo::DISCOVERED_WRITER ||
                       info.status == frtps::WriterDiscoveryInfo::CHANGED_QOS_WRITER;
    // Only writers that can reach this participant's readers: none for a closed world (a
    // simulated graph), those in the default partition otherwise (not another simulated graph's).
    const auto parts = info.info.m_qos.m_partition.names();
    const bool reaches =
        !local_only && (parts.empty() || std::find(parts.begin(), parts.end(), "") != parts.end());
    if (reaches)
      writer_seen(hash_guid(info.info.guid()), info.info.topicName().to_string(),
                  announced_identity(info.info.m_qos.m_userData.data_vec(), info.info.guid()),
                  false, alive);
    update(alive, hash_guid(info.info.guid()), info.info.topicName().to_string(),
           info.info.typeName().to_string(), true, profile_from(info.info.m_qos),
           hash_prefix(info.info.guid().guidPrefix),
           announced_identity(info.info.m_qos.m_userData.data_vec(), info.info.guid()));
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               frtps::ReaderDiscoveryInfo&& info) override {
    update(info.status == frtps::ReaderDiscoveryInfo::DISCOVERED_READER ||
               info.status == frtps::ReaderDiscoveryInfo::CHANGED_QOS_READER,
           hash_guid(info.info.guid()), info.info.topicName().to_string(),
           info.info.typeName().to_string(), false, profile_from(info.info.m_qos),
           hash_prefix(info.info.guid().guidPrefix), {});
  }
  void update(bool alive, std::uint64_t id, std::string topic, std::string type, bool writer,
              QosProfile qos, std::uint64_t participant_id, std::string identity) {
    {
      std::lock_guard<std::mutex> lock(discovery_mutex);
      if (alive)
        endpoints[id] =
            DiscoveredEndpoint{std::move(topic),   std::move(type), writer, qos, participant_id, {},
                               std::move(identity)};
      else
        endpoints.erase(id);
    }
    discovery_cv.notify_all();
  }

  fdds::Topic* topic(const std::string& name, const std::string& type_name) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = topics.find(name);
    if (it != topics.end()) {
      if (it->second->get_type_name() != type_name)
        throw std::runtime_error("topic '" + name + "' is already used with type " +
                                 it->second->get_type_name() + ", not " + type_name);
      return it->second;
    }
    if (!types.count(type_name)) {
      const TypeInfo* info = find_type(type_name);
      fdds::TypeSupport support(
          new EnvelopeType(type_name, info ? info->create_support() : nullptr));
      if (support.register_type(participant) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("cannot register type " + type_name);
      types.emplace(type_name, support);
    }
    fdds::Topic* t = participant->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("cannot create topic '" + name + "'");
    topics.emplace(name, t);
    return t;
  }
};

namespace {

class WriterImpl : public DdsWriter {
 public:
  WriterImpl(fdds::Publisher* pub, fdds::DataWriter* w, DdsSession::Impl& session,
             std::string topic)
      : pub_(pub), writer_(w), session_(session), topic_(std::move(topic)) {}
  ~WriterImpl() override {
    const std::uint64_t id = hash_guid(writer_->guid());
    pub_->delete_datawriter(writer_);
    session_.writer_seen(id, topic_, {}, true, false);
  }
  bool write(const void* sample) override {
    Envelope e;
    e.typed_in = sample;
    return count(writer_->write(&e));
  }
  bool write_raw(std::span<const std::uint8_t> payload) override {
    Envelope e;
    e.raw_in = &payload;
    return count(writer_->write(&e));
  }
  bool write_raw_lost(std::span<const std::uint8_t> payload) override {
    // A writer numbers its samples 1, 2, ...: the next one is written + 1.
    session_.mark_lost(hash_guid(writer_->guid()), written_ + 1);
    return write_raw(payload);
  }
  int matched_readers() const override {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  std::uint64_t id() const override { return hash_guid(writer_->guid()); }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    return writer_->wait_for_acknowledgments(duration(timeout)) == ReturnCode_t::RETCODE_OK;
  }

 private:
  bool count(bool ok) {
    if (ok) ++written_;
    return ok;
  }
  fdds::Publisher* pub_;
  fdds::DataWriter* writer_;
  DdsSession::Impl& session_;
  std::string topic_;
  std::uint64_t written_ = 0;
};

class ReaderImpl : public DdsReader, public fdds::DataReaderListener {
 public:
  /// Samples of the other processes, serialized, for the in-process bus (a reader on the wall
  /// clock): then this reader takes every sample itself as it arrives and hands on those of
  /// other participants; those of this participant's own writers (they come through the bus)
  /// are dropped.
  using Forward =
      std::function<void(std::shared_ptr<const std::vector<std::uint8_t>>, const SampleInfo&)>;
  ReaderImpl(fdds::Subscriber* sub, std::function<void()> on_data, DdsSession::Impl& session,
             Forward forward = nullptr)
      : sub_(sub), on_data_(std::move(on_data)), session_(session), forward_(std::move(forward)) {}
  ~ReaderImpl() override {
    if (reader_) {
      reader_->set_listener(nullptr);
      sub_->delete_datareader(reader_);
    }
  }
  void attach(fdds::DataReader* r) { reader_ = r; }

  bool take(void* sample, SampleInfo& info) override {
    Envelope e;
    e.typed_out = sample;
    return take_into(&e, info);
  }
  bool take_raw(std::vector<std::uint8_t>& payload, SampleInfo& info) override {
    Envelope e;
    e.raw_out = &payload;
    return take_into(&e, info);
  }
  int matched_writers() const override {
    if (forward_) return remote_writers_.load();
    fdds::SubscriptionMatchedStatus s;
    reader_->get_subscription_matched_status(s);
    return s.current_count;
  }
  std::uint64_t lost_samples() const override {
    // Polled, not a listener callback: nothing extra on the receive path.
    fdds::SampleLostStatus s;
    reader_->get_sample_lost_status(s);
    lost_ += static_cast<std::uint64_t>(s.total_count_change);
    return lost_;
  }

  // Fast DDS may call it inside create_datareader(), before attach(): from `r`, not reader_.
  // It holds the reader's lock meanwhile, so the forwarding takes no lock of its own into
  // Fast DDS (one that a taking thread could hold the other way round).
  void on_data_available(fdds::DataReader* r) override {
    if (!forward_) {
      if (on_data_) on_data_();
      return;
    }
    fdds::SampleInfo si;
    for (;;) {
      auto bytes = std::make_shared<std::vector<std::uint8_t>>();
      Envelope e;
      e.raw_out = bytes.get();
      if (r->take_next_sample(&e, &si) != ReturnCode_t::RETCODE_OK) return;
      if (!si.valid_data || si.sample_identity.writer_guid().guidPrefix == session_.prefix)
        continue;  // a change of instance state, or this process's own sample
      SampleInfo info;
      fill_info(si, info);
      if (session_.is_lost(info.writer_id, info.sequence)) continue;
      forward_(std::move(bytes), info);
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    frtps::GUID_t writer;
    frtps::iHandle2GUID(writer, s.last_publication_handle);
    if (writer.guidPrefix != session_.prefix) remote_writers_ += s.current_count_change;
  }

 private:
  bool take_into(Envelope* e, SampleInfo& info) {
    fdds::SampleInfo si;
    while (reader_->take_next_sample(e, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;  // instance state changes carry no sample
      fill_info(si, info);
      if (session_.is_lost(info.writer_id, info.sequence)) continue;
      return true;
    }
    return false;
  }

  fdds::Subscriber* sub_;
  fdds::DataReader* reader_ = nullptr;
  std::function<void()> on_data_;
  DdsSession::Impl& session_;
  mutable std::uint64_t lost_ = 0;
  const Forward forward_;
  std::atomic<int> remote_writers_{0};
};

/// A writer on the wall clock: the readers of this process through the in-process bus, those of
/// the other processes through DDS. A sample goes to DDS only when a reader of another process
/// is matched, or when the writer keeps a history for late readers (transient local).
class HybridWriter : public DdsWriter, public fdds::DataWriterListener {
 public:
  HybridWriter(DdsSession::Impl& session, bool keeps_history)
      : session_(session), keeps_history_(keeps_history) {}
  ~HybridWriter() override {
    dds_.reset();  // its listener calls end first
    local_.reset();
  }
  void attach(std::unique_ptr<DdsWriter> dds, std::shared_ptr<local::Writer> local) {
    dds_ = std::move(dds);
    local_ = std::move(local);
  }
  bool write(const void* sample) override {
    auto bytes = local_->write_serialized(sample);
    if (!bytes) return false;
    return !to_dds() || dds_->write_raw(*bytes);
  }
  bool write_raw(std::span<const std::uint8_t> payload) override {
    const bool ok = local_->write_raw(payload);
    return (!to_dds() || dds_->write_raw(payload)) && ok;
  }
  bool write_raw_lost(std::span<const std::uint8_t> payload) override {
    local_->write_raw_lost(payload);
    return !to_dds() || dds_->write_raw_lost(payload);
  }
  int matched_readers() const override {
    return local_->matched_readers() + remote_readers_.load(std::memory_order_relaxed);
  }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    return !to_dds() || dds_->wait_for_acknowledgments(timeout);
  }
  std::uint64_t id() const override { return dds_->id(); }
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    frtps::GUID_t reader;
    frtps::iHandle2GUID(reader, s.last_subscription_handle);
    if (reader.guidPrefix != session_.prefix)
      remote_readers_.fetch_add(s.current_count_change, std::memory_order_acq_rel);
  }

 private:
  bool to_dds() const {
    return keeps_history_ || remote_readers_.load(std::memory_order_acquire) > 0;
  }
  DdsSession::Impl& session_;
  const bool keeps_history_;
  std::unique_ptr<DdsWriter> dds_;
  std::shared_ptr<local::Writer> local_;
  std::atomic<int> remote_readers_{0};
};

/// A reader on the wall clock: one queue, the in-process bus reader's, which this process's
/// writers fill inside their write() and the DDS reader fills with the other processes' samples
/// as they arrive.
class HybridReader : public DdsReader {
 public:
  explicit HybridReader(std::unique_ptr<DdsReader> local) : local_(std::move(local)) {}
  ~HybridReader() override {
    dds_.reset();  // nothing more forwarded
    local_.reset();
  }
  void attach(std::unique_ptr<ReaderImpl> dds) { dds_ = std::move(dds); }
  bool take(void* sample, SampleInfo& info) override { return local_->take(sample, info); }
  bool take_raw(std::vector<std::uint8_t>& payload, SampleInfo& info) override {
    return local_->take_raw(payload, info);
  }
  int matched_writers() const override {
    return local_->matched_writers() + dds_->matched_writers();
  }
  std::uint64_t lost_samples() const override { return dds_->lost_samples(); }
  DdsReader& local() { return *local_; }

 private:
  std::unique_ptr<DdsReader> local_;
  std::unique_ptr<ReaderImpl> dds_;
};

}  // namespace

DdsSession::DdsSession(int domain, const std::string& participant_name, bool local_only,
                       const NetworkOptions& network, const SecurityOptions& security)
    : impl_(std::make_unique<Impl>()) {
  fdds::DomainParticipantQos pqos;
  pqos.name(participant_name);
  // Rig load (1 kHz state topics next to 1.8 MB stereo images at 30 Hz) overflows the default
  // buffers, and small best-effort samples are then dropped: shared memory between processes
  // of one host with a segment that holds several images and a deep port queue, and UDP (other
  // hosts) with socket buffers of 4 MiB (the kernel caps them at net.core.rmem_max).
  pqos.transport().use_builtin_transports = false;
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(16 * 1024 * 1024);
  shm->port_queue_capacity(4096);
  pqos.transport().user_transports.push_back(shm);
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->sendBufferSize = 4 * 1024 * 1024;
  udp->receiveBufferSize = 4 * 1024 * 1024;
  if (!network.address.empty()) udp->interfaceWhiteList.push_back(network.address);
  pqos.transport().user_transports.push_back(udp);
  if (local_only && security.enabled())
    throw std::invalid_argument(
        "a closed world (a graph on the simulated clock) is one process and is not secured");
  if (security.enabled() && network.discovery_server)
    if (const auto why = secure_discovery_server_unsupported(); !why.empty())
      throw std::runtime_error(why);
  apply_discovery(pqos, network);
  apply_security(pqos, security);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  impl_->local_only = local_only;
  if (security.enabled()) impl_->secured_as = security.identity;
  impl_->participant = factory->create_participant(static_cast<fdds::DomainId_t>(domain), pqos,
                                                   impl_.get(), fdds::StatusMask::none());
  if (!impl_->participant) {
    // A small /dev/shm (containers) cannot hold the segment: Fast DDS's own transports then.
    fdds::DomainParticipantQos fallback;
    fallback.name(participant_name);
    if (!network.address.empty()) {
      fallback.transport().use_builtin_transports = false;
      auto udp_only = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      udp_only->interfaceWhiteList.push_back(network.address);
      fallback.transport().user_transports.push_back(udp_only);
    }
    apply_discovery(fallback, network);
    apply_security(fallback, security);
    impl_->participant = factory->create_participant(
        static_cast<fdds::DomainId_t>(domain), fallback, impl_.get(), fdds::StatusMask::none());
  }
  if (!impl_->participant && security.enabled())
    throw std::runtime_error(
        "cannot create a secured DDS participant on domain " + std::to_string(domain) +
        ": DDS Security refused the files of identity '" + security.identity + "' (" +
        security.permissions + " and its neighbours); 'hubot security check' says why");
  if (!impl_->participant)
    throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain));
  impl_->domain = domain;
  // A closed world (a graph on the simulated clock): its endpoints are on the in-process bus
  // (local_bus.hpp), never DDS endpoints. No sample arrives from elsewhere, on no thread; and
  // none of its samples leaves: a simulation started on the rig's domain must never reach the
  // rig (a simulated arbiter's commands heard by the real Raven bridge). The participant stays,
  // with no endpoint, so the process is seen on the domain.
  // HUBOT_SIM_THROUGH_DDS=1: the closed world through Fast DDS instead, its endpoints in a
  // partition named after this participant, which no other participant's endpoints are in —
  // the reference the benchmark measures the bus against (docs/performance.md).
  impl_->prefix = impl_->participant->guid().guidPrefix;
  const char* through_dds = std::getenv("HUBOT_SIM_THROUGH_DDS");
  if (local_only && !(through_dds && std::string(through_dds) == "1")) {
    impl_->bus = std::make_unique<local::Bus>(participant_id());
    return;
  }
  // The wall clock: the readers and writers of this process meet on the in-process bus, and
  // DDS carries only what another process reads or writes. HUBOT_IN_PROCESS_BUS=0: everything
  // through Fast DDS, as before the bus (the reference docs/performance.md measures it against).
  const char* bus = std::getenv("HUBOT_IN_PROCESS_BUS");
  if (!local_only && !(bus && std::string(bus) == "0"))
    impl_->bus = std::make_unique<local::Bus>(participant_id());
  fdds::PublisherQos pub_qos = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos sub_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (local_only) {
    std::ostringstream name;
    name << "hubot-private-" << impl_->participant->guid().guidPrefix;
    pub_qos.partition().push_back(name.str().c_str());
    sub_qos.partition().push_back(name.str().c_str());
  }
  impl_->publisher = impl_->participant->create_publisher(pub_qos);
  impl_->subscriber = impl_->participant->create_subscriber(sub_qos);
  if (!impl_->publisher || !impl_->subscriber)
    throw std::runtime_error("cannot create the DDS publisher and subscriber");
}

DdsSession::~DdsSession() {
  on_writers_changed(nullptr);
  impl_->bus.reset();
  if (impl_->participant) {
    impl_->participant->set_listener(nullptr);
    impl_->participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
  }
}

void DdsSession::announce_closed_world(const std::string& graph,
                                       const std::vector<std::string>& topics) {
  std::string text = std::string(kClosedWorld) + graph + "\n";
  for (const auto& t : topics) text += t + "\n";
  fdds::DomainParticipantQos q;
  impl_->participant->get_qos(q);
  q.user_data().data_vec(std::vector<frtps::octet>(text.begin(), text.end()));
  impl_->participant->set_qos(q);
}

std::vector<ClosedWorld> DdsSession::closed_worlds() const {
  std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
  std::vector<ClosedWorld> out;
  for (const auto& [id, w] : impl_->closed_worlds) out.push_back(w);
  return out;
}

std::uint64_t DdsSession::participant_id() const {
  return hash_prefix(impl_->participant->guid().guidPrefix);
}

int DdsSession::domain() const { return impl_->domain; }

void DdsSession::use_clock(std::function<std::int64_t()> now_ns) {
  if (impl_->closed()) impl_->bus->use_clock(std::move(now_ns));
}

std::shared_ptr<DdsWriter> DdsSession::create_writer(const std::string& topic,
                                                     const std::string& type, const QosProfile& qos,
                                                     const std::string& identity) {
  if (impl_->closed()) {
    Impl* impl = impl_.get();
    auto changed = [impl](const std::string& t) {
      std::lock_guard<std::mutex> lock(impl->changed_mutex);
      if (impl->writers_changed) impl->writers_changed(t);
    };
    const std::string who =
        identity.empty() ? impl_->participant->get_qos().name().to_string() : identity;
    auto w = impl_->bus->create_writer(topic, type, qos, who, changed);
    changed(topic);
    return w;
  }
  fdds::Topic* t = impl_->topic(topic, type);
  fdds::DataWriterQos wqos = impl_->publisher->get_default_datawriter_qos();
  apply(wqos, qos);
  const std::string who =
      identity.empty() ? impl_->participant->get_qos().name().to_string() : identity;
  const std::string announced = std::string(kIdentityTag) + who;
  wqos.user_data().data_vec(std::vector<frtps::octet>(announced.begin(), announced.end()));
  std::shared_ptr<HybridWriter> hybrid;
  if (impl_->bus)
    hybrid = std::make_shared<HybridWriter>(
        *impl_, qos.durability == QosProfile::Durability::kTransientLocal);
  fdds::DataWriter* w = impl_->publisher->create_datawriter(
      t, wqos, hybrid.get(),
      hybrid ? fdds::StatusMask::publication_matched() : fdds::StatusMask::none());
  if (!w && !impl_->secured_as.empty())
    throw std::runtime_error("access control refused a writer of topic '" + topic +
                             "': identity '" + impl_->secured_as +
                             "' may not publish it (its permissions.xml)");
  if (!w) throw std::runtime_error("cannot create a writer on topic '" + topic + "'");
  auto writer = std::make_unique<WriterImpl>(impl_->publisher, w, *impl_, topic);
  impl_->writer_seen(hash_guid(w->guid()), topic, who, true, true);
  if (!hybrid) return writer;
  // The bus writer carries the DDS writer's id, the one writers_of() and the single-writer
  // rule know it by.
  auto local = impl_->bus->create_writer(topic, type, qos, who, nullptr, hash_guid(w->guid()));
  hybrid->attach(std::move(writer), std::move(local));
  return hybrid;
}

std::vector<WriterIdentity> DdsSession::writers_of(const std::string& topic) const {
  if (impl_->closed()) return impl_->bus->writers_of(topic);
  std::vector<std::pair<std::uint64_t, WriterIdentity>> found;
  {
    std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
    for (const auto& [id, w] : impl_->writers)
      if (w.topic == topic) found.push_back({w.order, WriterIdentity{id, w.identity}});
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<WriterIdentity> out;
  for (auto& [order, w] : found) out.push_back(std::move(w));
  return out;
}

void DdsSession::on_writers_changed(std::function<void(const std::string&)> callback) {
  std::lock_guard<std::mutex> lock(impl_->changed_mutex);
  impl_->writers_changed = std::move(callback);
}

std::unique_ptr<DdsReader> DdsSession::create_reader(const std::string& topic,
                                                     const std::string& type, const QosProfile& qos,
                                                     std::function<void()> on_data) {
  if (impl_->closed()) return impl_->bus->create_reader(topic, type, qos, std::move(on_data));
  fdds::Topic* t = impl_->topic(topic, type);
  fdds::DataReaderQos rqos = impl_->subscriber->get_default_datareader_qos();
  apply(rqos, qos);
  const bool hybrid = impl_->bus != nullptr;
  // On the wall clock the bus reader first: the DDS reader forwards into it from its creation.
  std::unique_ptr<HybridReader> both;
  ReaderImpl::Forward forward;
  if (hybrid) {
    both = std::make_unique<HybridReader>(
        impl_->bus->create_reader(topic, type, qos, std::move(on_data)));
    forward = impl_->bus->inlet(both->local());
  }
  auto reader = std::make_unique<ReaderImpl>(impl_->subscriber, hybrid ? nullptr : on_data, *impl_,
                                             std::move(forward));
  fdds::DataReader* r = impl_->subscriber->create_datareader(
      t, rqos, reader.get(),
      hybrid ? fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched()
             : fdds::StatusMask::data_available());
  if (!r && !impl_->secured_as.empty())
    throw std::runtime_error("access control refused a reader of topic '" + topic +
                             "': identity '" + impl_->secured_as +
                             "' may not subscribe to it (its permissions.xml)");
  if (!r) throw std::runtime_error("cannot create a reader on topic '" + topic + "'");
  reader->attach(r);
  if (!hybrid) return reader;
  both->attach(std::move(reader));
  return both;
}

bool DdsSession::bypass(DdsWriter& writer, DdsReader& reader) {
  if (impl_->closed()) return impl_->bus->bypass(writer.id(), reader);
  auto* w = dynamic_cast<HybridWriter*>(&writer);
  auto* r = dynamic_cast<HybridReader*>(&reader);
  return w && r && impl_->bus->bypass(w->id(), r->local());
}

std::vector<DiscoveredEndpoint> DdsSession::discovered() const {
  if (impl_->closed()) return impl_->bus->endpoints();
  std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
  std::vector<DiscoveredEndpoint> out;
  for (const auto& [id, e] : impl_->endpoints) {
    out.push_back(e);
    if (auto n = impl_->participant_names.find(e.participant); n != impl_->participant_names.end())
      out.back().participant_name = n->second;
  }
  return out;
}

std::optional<DiscoveredEndpoint> DdsSession::wait_for_writer(
    const std::string& topic, std::chrono::nanoseconds timeout) const {
  if (impl_->closed()) return impl_->bus->wait_for_writer(topic, timeout);
  std::unique_lock<std::mutex> lock(impl_->discovery_mutex);
  std::optional<DiscoveredEndpoint> found;
  impl_->discovery_cv.wait_for(lock, timeout, [&] {
    for (const auto& [id, e] : impl_->endpoints)
      if (e.writer && e.topic == topic) {
        found = e;
        return true;
      }
    return false;
  });
  return found;
}

}  // namespace hubot

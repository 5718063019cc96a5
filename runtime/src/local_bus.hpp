// The in-process bus: its writers hand each sample, as the CDR bytes DDS would carry, to the
// matching readers of the same process inside write(), as rclcpp's intra-process manager does.
// No DDS entity, thread or lock of Fast DDS is on the path. A graph on the simulated clock has
// only this bus (a closed world); on the wall clock each writer and reader is also a DDS
// endpoint, for the other processes only (dds.cpp). It keeps the DDS rules the runtime relies on: a
// reader matches writers of its topic and type whose QoS serves it (qos_incompatibility), keep-last
// depth per reader, a transient-local writer's history for late readers, sequence numbers per
// writer (a sample written to be lost is a gap), and the writers of each topic with their
// identities. Internal to the runtime (dds.cpp).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hubot/runtime/dds.hpp"

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace hubot::local {

struct Sample {
  std::shared_ptr<const std::vector<std::uint8_t>> bytes;  ///< with the encapsulation header
  SampleInfo info;
};

struct ReaderState;
struct WriterState;
class Bus;

/// A writer on the bus.
class Writer final : public DdsWriter {
 public:
  Writer(Bus& bus, WriterState* state, std::function<void(const std::string&)> changed);
  ~Writer() override;
  bool write(const void* sample) override { return write_serialized(sample) != nullptr; }
  /// Serializes the sample once and delivers it; the bytes (null if it cannot be serialized),
  /// for a DDS writer of the same sample.
  std::shared_ptr<const std::vector<std::uint8_t>> write_serialized(const void* sample);
  bool write_raw(std::span<const std::uint8_t> payload) override;
  bool write_raw_lost(std::span<const std::uint8_t> payload) override;
  int matched_readers() const override;
  bool wait_for_acknowledgments(std::chrono::nanoseconds) override {
    return true;
  }  // delivered inside write()
  std::uint64_t id() const override;

 private:
  Bus& bus_;
  WriterState* state_;
  std::function<void(const std::string&)> changed_;
  eprosima::fastdds::dds::TopicDataType* support_ = nullptr;
};

class Bus {
 public:
  explicit Bus(std::uint64_t participant_id) : participant_(participant_id) {}
  ~Bus();
  /// The clock samples are stamped with (source_time); the system clock until given.
  void use_clock(std::function<std::int64_t()> now_ns) { now_ns_ = std::move(now_ns); }

  /// `writers_changed(topic)` is called when a writer appears or goes (outside the bus lock).
  /// `id`: the writer's id in its samples' SampleInfo (0: the bus numbers it).
  std::shared_ptr<Writer> create_writer(const std::string& topic, const std::string& type,
                                        const QosProfile& qos, const std::string& identity,
                                        std::function<void(const std::string&)> writers_changed,
                                        std::uint64_t id = 0);
  std::unique_ptr<DdsReader> create_reader(const std::string& topic, const std::string& type,
                                           const QosProfile& qos, std::function<void()> on_data);

  /// What hands a sample from elsewhere (another process, through DDS) to `reader`, one of
  /// this bus's, as if written here: into its queue (keep-last as its QoS says), then its
  /// callback.
  std::function<void(std::shared_ptr<const std::vector<std::uint8_t>>, const SampleInfo&)> inlet(
      DdsReader& reader);

  /// `reader` (one of this bus's) no longer gets the samples of the writer `writer_id` from
  /// the bus (DdsSession::bypass); false if it is not one of this bus's readers.
  bool bypass(std::uint64_t writer_id, DdsReader& reader);

  std::vector<DiscoveredEndpoint> endpoints() const;
  std::vector<WriterIdentity> writers_of(const std::string& topic) const;
  /// Waits up to `timeout` for a writer on `topic`.
  std::optional<DiscoveredEndpoint> wait_for_writer(const std::string& topic,
                                                    std::chrono::nanoseconds timeout) const;

  // For the writers and readers.
  void remove_writer(WriterState* w);
  void remove_reader(ReaderState* r);
  /// The writer's sample to its matched readers; false if it cannot be serialized.
  bool publish(WriterState& w, std::shared_ptr<const std::vector<std::uint8_t>> bytes, bool lost);
  eprosima::fastdds::dds::TopicDataType* support(const std::string& type);
  int matched_readers(const WriterState& w) const;
  int matched_writers(const ReaderState& r) const;

 private:
  static bool matches(const WriterState& w, const ReaderState& r);
  std::uint64_t participant_;
  std::function<std::int64_t()> now_ns_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::uint64_t next_id_ = 1;
  std::vector<WriterState*> writers_;
  std::vector<std::weak_ptr<ReaderState>> readers_;
  std::map<std::string, std::unique_ptr<eprosima::fastdds::dds::TopicDataType>> supports_;
};

}  // namespace hubot::local

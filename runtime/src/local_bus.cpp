#include "local_bus.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "hubot/idl/types.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

namespace hubot::local {

struct WriterState {
  std::uint64_t id = 0;
  std::string topic, type, identity;
  QosProfile qos;
  std::uint64_t sequence = 0;  // under the bus lock
  std::deque<Sample> history;  // transient local: the last `depth` samples, for late readers
  std::vector<std::weak_ptr<ReaderState>> matched;  // under the bus lock
};

struct ReaderState {
  std::uint64_t id = 0;
  std::string topic, type;
  QosProfile qos;
  std::mutex queue_mutex;
  std::deque<Sample> queue;
  // Held while on_data runs, so a reader going away waits for a delivery in progress; recursive:
  // a callback may publish to a topic its own component reads.
  std::recursive_mutex callback_mutex;
  std::function<void()> on_data;
  int matched_writers = 0;              // under the bus lock
  std::vector<std::uint64_t> bypassed;  // writers it takes from elsewhere; under the bus lock

  void push(const Sample& s) {
    std::lock_guard<std::mutex> lock(queue_mutex);
    queue.push_back(s);
    if (qos.history == QosProfile::History::kKeepLast && qos.depth > 0)
      while (queue.size() > static_cast<std::size_t>(qos.depth)) queue.pop_front();
  }
  void notify() {
    std::lock_guard<std::recursive_mutex> lock(callback_mutex);
    if (on_data) on_data();
  }
};

namespace {

class Reader final : public DdsReader {
 public:
  Reader(Bus& bus, std::shared_ptr<ReaderState> state) : bus_(bus), state_(std::move(state)) {
    support_ = bus_.support(state_->type);
  }
  ~Reader() override {
    {
      std::lock_guard<std::recursive_mutex> lock(state_->callback_mutex);
      state_->on_data = nullptr;
    }
    bus_.remove_reader(state_.get());
  }
  bool take(void* sample, SampleInfo& info) override {
    Sample s;
    while (next(s)) {
      if (!support_) return false;
      // A view of the bytes, not a copy: the payload gives its pointer back before it is destroyed.
      frtps::SerializedPayload_t view;
      view.data = const_cast<std::uint8_t*>(s.bytes->data());
      view.length = view.max_size = static_cast<std::uint32_t>(s.bytes->size());
      bool ok = false;
      try {
        ok = support_->deserialize(&view, sample);
      } catch (...) {
        ok = false;  // a malformed raw payload
      }
      view.data = nullptr;
      if (!ok) continue;
      info = s.info;
      return true;
    }
    return false;
  }
  bool take_raw(std::vector<std::uint8_t>& payload, SampleInfo& info) override {
    Sample s;
    if (!next(s)) return false;
    payload.assign(s.bytes->begin(), s.bytes->end());
    info = s.info;
    return true;
  }
  int matched_writers() const override;
  std::uint64_t lost_samples() const override { return 0; }  // nothing is lost in a process
  ReaderState& state() { return *state_; }
  std::shared_ptr<ReaderState> shared_state() const { return state_; }

 private:
  bool next(Sample& s) {
    std::lock_guard<std::mutex> lock(state_->queue_mutex);
    if (state_->queue.empty()) return false;
    s = std::move(state_->queue.front());
    state_->queue.pop_front();
    return true;
  }
  Bus& bus_;
  std::shared_ptr<ReaderState> state_;
  fdds::TopicDataType* support_ = nullptr;
};

int Reader::matched_writers() const { return bus_.matched_writers(*state_); }

}  // namespace

Writer::Writer(Bus& bus, WriterState* state, std::function<void(const std::string&)> changed)
    : bus_(bus), state_(state), changed_(std::move(changed)) {
  support_ = bus_.support(state_->type);
}

Writer::~Writer() {
  const std::string topic = state_->topic;
  bus_.remove_writer(state_);
  if (changed_) changed_(topic);
}

std::shared_ptr<const std::vector<std::uint8_t>> Writer::write_serialized(const void* sample) {
  if (!support_) return nullptr;
  auto* data = const_cast<void*>(sample);
  const std::uint32_t n = support_->getSerializedSizeProvider(data)();
  // Serialized straight into the bytes the readers share: one copy of the sample.
  auto bytes = std::make_shared<std::vector<std::uint8_t>>(n);
  frtps::SerializedPayload_t view;
  view.data = bytes->data();
  view.max_size = n;
  const bool ok = support_->serialize(data, &view);
  const std::uint32_t length = view.length;
  view.data = nullptr;  // not the payload's to free
  if (!ok) return nullptr;
  bytes->resize(length);
  bus_.publish(*state_, bytes, false);
  return bytes;
}

bool Writer::write_raw(std::span<const std::uint8_t> payload) {
  return bus_.publish(
      *state_, std::make_shared<const std::vector<std::uint8_t>>(payload.begin(), payload.end()),
      false);
}

bool Writer::write_raw_lost(std::span<const std::uint8_t> payload) {
  return bus_.publish(
      *state_, std::make_shared<const std::vector<std::uint8_t>>(payload.begin(), payload.end()),
      true);
}

int Writer::matched_readers() const { return bus_.matched_readers(*state_); }

std::uint64_t Writer::id() const { return state_->id; }

std::function<void(std::shared_ptr<const std::vector<std::uint8_t>>, const SampleInfo&)> Bus::inlet(
    DdsReader& reader) {
  std::weak_ptr<ReaderState> state = dynamic_cast<Reader&>(reader).shared_state();
  return [state](std::shared_ptr<const std::vector<std::uint8_t>> bytes, const SampleInfo& info) {
    auto r = state.lock();
    if (!r) return;
    r->push(Sample{std::move(bytes), info});
    r->notify();
  };
}

bool Bus::bypass(std::uint64_t writer_id, DdsReader& reader) {
  auto* r = dynamic_cast<Reader*>(&reader);
  if (!r) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  r->state().bypassed.push_back(writer_id);
  return true;
}

Bus::~Bus() = default;

fdds::TopicDataType* Bus::support(const std::string& type) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = supports_.find(type);
  if (it == supports_.end()) {
    const TypeInfo* info = find_type(type);
    it = supports_
             .emplace(type,
                      std::unique_ptr<fdds::TopicDataType>(info ? info->create_support() : nullptr))
             .first;
  }
  return it->second.get();
}

bool Bus::matches(const WriterState& w, const ReaderState& r) {
  return w.topic == r.topic && w.type == r.type && !qos_incompatibility(w.qos, r.qos);
}

std::shared_ptr<Writer> Bus::create_writer(const std::string& topic, const std::string& type,
                                           const QosProfile& qos, const std::string& identity,
                                           std::function<void(const std::string&)> writers_changed,
                                           std::uint64_t id) {
  auto* w = new WriterState;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const WriterState* o : writers_)
      if (o->topic == topic && o->type != type)
        throw std::runtime_error("topic '" + topic + "' is already used with type " + o->type +
                                 ", not " + type);
    w->id = id != 0 ? id : (participant_ << 16) ^ next_id_++;
    w->topic = topic;
    w->type = type;
    w->identity = identity;
    w->qos = qos;
    for (auto it = readers_.begin(); it != readers_.end();) {
      auto r = it->lock();
      if (!r) {
        it = readers_.erase(it);
        continue;
      }
      if (matches(*w, *r)) {
        w->matched.push_back(r);
        ++r->matched_writers;
      }
      ++it;
    }
    writers_.push_back(w);
  }
  changed_.notify_all();
  auto writer = std::make_shared<Writer>(*this, w, std::move(writers_changed));
  return writer;
}

std::unique_ptr<DdsReader> Bus::create_reader(const std::string& topic, const std::string& type,
                                              const QosProfile& qos,
                                              std::function<void()> on_data) {
  auto r = std::make_shared<ReaderState>();
  bool history = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    r->id = (participant_ << 16) ^ next_id_++;
    r->topic = topic;
    r->type = type;
    r->qos = qos;
    r->on_data = std::move(on_data);
    for (WriterState* w : writers_) {
      if (!matches(*w, *r)) continue;
      w->matched.push_back(r);
      ++r->matched_writers;
      // A late reader that asks for it gets a transient-local writer's history.
      if (qos.durability == QosProfile::Durability::kTransientLocal)
        for (const Sample& s : w->history) {
          r->push(s);
          history = true;
        }
    }
    readers_.push_back(r);
  }
  auto reader = std::make_unique<Reader>(*this, r);
  if (history) r->notify();
  return reader;
}

void Bus::remove_writer(WriterState* w) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& weak : w->matched)
      if (auto r = weak.lock()) --r->matched_writers;
    std::erase(writers_, w);
  }
  delete w;
  changed_.notify_all();
}

void Bus::remove_reader(ReaderState* r) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (WriterState* w : writers_)
    std::erase_if(w->matched, [&](const std::weak_ptr<ReaderState>& m) {
      auto p = m.lock();
      return !p || p.get() == r;
    });
  std::erase_if(readers_, [&](const std::weak_ptr<ReaderState>& m) {
    auto p = m.lock();
    return !p || p.get() == r;
  });
}

bool Bus::publish(WriterState& w, std::shared_ptr<const std::vector<std::uint8_t>> bytes,
                  bool lost) {
  Sample s;
  s.bytes = std::move(bytes);
  std::vector<std::shared_ptr<ReaderState>> to;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    s.info.sequence = ++w.sequence;
    if (lost) return true;  // a gap in this writer's sequence numbers
    const std::int64_t now = now_ns_ ? now_ns_()
                                     : std::chrono::duration_cast<std::chrono::nanoseconds>(
                                           std::chrono::system_clock::now().time_since_epoch())
                                           .count();
    s.info.source_time = std::chrono::nanoseconds(now);
    s.info.writer_id = w.id;
    if (w.qos.durability == QosProfile::Durability::kTransientLocal) {
      w.history.push_back(s);
      const std::size_t keep = w.qos.history == QosProfile::History::kKeepLast
                                   ? static_cast<std::size_t>(std::max(1, w.qos.depth))
                                   : 1000;
      while (w.history.size() > keep) w.history.pop_front();
    }
    to.reserve(w.matched.size());
    for (const auto& weak : w.matched)
      if (auto r = weak.lock())
        if (std::find(r->bypassed.begin(), r->bypassed.end(), w.id) == r->bypassed.end())
          to.push_back(std::move(r));
  }
  for (const auto& r : to) r->push(s);
  for (const auto& r : to) r->notify();
  return true;
}

int Bus::matched_readers(const WriterState& w) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(std::count_if(w.matched.begin(), w.matched.end(),
                                        [](const auto& r) { return !r.expired(); }));
}

int Bus::matched_writers(const ReaderState& r) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return r.matched_writers;
}

std::vector<DiscoveredEndpoint> Bus::endpoints() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<DiscoveredEndpoint> out;
  for (const WriterState* w : writers_)
    out.push_back({w->topic, w->type, true, w->qos, participant_, {}, w->identity});
  for (const auto& weak : readers_)
    if (auto r = weak.lock())
      out.push_back({r->topic, r->type, false, r->qos, participant_, {}, {}});
  return out;
}

std::vector<WriterIdentity> Bus::writers_of(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<WriterIdentity> out;
  for (const WriterState* w : writers_)
    if (w->topic == topic) out.push_back({w->id, w->identity});
  return out;
}

std::optional<DiscoveredEndpoint> Bus::wait_for_writer(const std::string& topic,
                                                       std::chrono::nanoseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  std::optional<DiscoveredEndpoint> found;
  changed_.wait_for(lock, timeout, [&] {
    for (const WriterState* w : writers_)
      if (w->topic == topic) {
        found = DiscoveredEndpoint{w->topic, w->type, true, w->qos, participant_, {}, w->identity};
        return true;
      }
    return false;
  });
  return found;
}

}  // namespace hubot::local

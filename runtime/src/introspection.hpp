// What every process of a wall-clock graph tells about itself (docs/introspection.md): its
// components, their ports, parameters and counts once a second on `hubot/nodes`, and the
// answers to `hubot param set` on `hubot/parameter_replies`. Internal to the runtime.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/process.hpp"

namespace hubot {

/// The QoS of the runtime's own topics: the state is latched (a tool that joins gets each
/// process's latest at once); requests and replies are reliable.
QosProfile node_state_qos();
QosProfile parameter_qos();

class Introspection {
 public:
  Introspection(Process& process, Process::Impl& impl);
  ~Introspection();  // stops its thread; no reply is sent after
  Introspection(const Introspection&) = delete;
  Introspection& operator=(const Introspection&) = delete;

 private:
  void loop();
  void publish_state();
  void on_requests();

  Process& process_;
  Process::Impl& impl_;
  std::shared_ptr<DdsWriter> state_;
  std::shared_ptr<DdsWriter> replies_;
  std::unique_ptr<DdsReader> requests_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool requests_pending_ = false;
  bool state_due_ = false;
  std::uint32_t seq_ = 0;
  std::thread thread_;
};

}  // namespace hubot

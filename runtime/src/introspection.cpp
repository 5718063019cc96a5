// What a process of a wall-clock graph tells about itself: see introspection.hpp.
#include "introspection.hpp"

#include <unistd.h>

#include <algorithm>

#include "host.hpp"
#include "hubot/idl/topics.hpp"

namespace hubot {

QosProfile node_state_qos() { return builtin_qos_profiles().at("latched"); }

QosProfile parameter_qos() { return builtin_qos_profiles().at("default"); }

namespace {

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace

Introspection::Introspection(Process& process, Process::Impl& impl)
    : process_(process), impl_(impl) {
  DdsSession& dds = *impl_.session;
  const std::string who = impl_.graph_name() + " (runtime of process " + impl_.options.name + ")";
  state_ = dds.create_writer(std::string(topics::graph_nodes.name),
                             std::string(type_name_of<msg::ProcessState>), node_state_qos(), who);
  replies_ =
      dds.create_writer(std::string(topics::parameter_replies.name),
                        std::string(type_name_of<msg::ParameterReply>), parameter_qos(), who);
  requests_ =
      dds.create_reader(std::string(topics::parameter_requests.name),
                        std::string(type_name_of<msg::ParameterRequest>), parameter_qos(), [this] {
                          {
                            std::lock_guard<std::mutex> lock(mutex_);
                            requests_pending_ = true;
                          }
                          cv_.notify_all();
                        });
  thread_ = std::thread([this] { loop(); });
}

Introspection::~Introspection() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  requests_.reset();
}

void Introspection::loop() {
  name_this_thread("hubot introspect");
  auto next = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (std::chrono::steady_clock::now() >= next) {
      lock.unlock();
      publish_state();
      lock.lock();
      next += std::chrono::seconds(1);
      continue;
    }
    cv_.wait_until(lock, next, [this] { return stop_ || requests_pending_ || state_due_; });
    if (state_due_ && !stop_) {
      state_due_ = false;
      lock.unlock();
      publish_state();  // a parameter just changed: tell it now, not at the next second
      lock.lock();
    }
    if (requests_pending_ && !stop_) {
      requests_pending_ = false;
      lock.unlock();
      on_requests();
      lock.lock();
    }
  }
}

void Introspection::publish_state() {
  msg::ProcessState s;
  set_stamp(s.header(), impl_.now_ns());
  s.header().seq(++seq_);
  s.graph(impl_.graph_name());
  s.process(impl_.options.name);
  s.host(impl_.hosts.empty() ? std::string() : impl_.hosts.front()->graph_host());
  s.machine(host_name());
  s.pid(static_cast<std::int32_t>(getpid()));
  s.processes(static_cast<std::uint32_t>(std::max(0, impl_.options.graph_processes)));
  for (const auto& h : impl_.hosts) {
    msg::NodeState n;
    n.name(h->name());
    n.type(h->type());
    n.state(impl_.stop_flag.load() ? "stopping" : "running");
    std::uint64_t callbacks = 0, errors = 0, published = 0;
    {
      std::lock_guard<std::mutex> lock(h->counters_mutex);
      for (const auto& src : h->sources) {
        callbacks += src->callbacks.load(std::memory_order_relaxed);
        errors += src->errors.load(std::memory_order_relaxed);
      }
      for (const auto& w : h->writers) published += w->written.load(std::memory_order_relaxed);
    }
    n.callbacks(callbacks);
    n.errors(errors);
    n.published(published);
    for (const auto& p : h->ports()) {
      msg::NodePort port;
      port.topic(p.topic);
      port.type(p.spec.type);
      port.output(p.spec.direction == PortDirection::kOutput);
      port.qos(p.qos_name + " (" + describe(p.qos) + ")");
      n.ports().push_back(std::move(port));
    }
    {
      std::lock_guard<std::mutex> lock(h->counters_mutex);
      for (const auto& [t, output] : h->raw_ports) {
        msg::NodePort port;
        port.topic(t.topic);
        port.type(t.type);
        port.output(output);
        port.qos("serialized (" + describe(t.qos) + ")");
        n.ports().push_back(std::move(port));
      }
    }
    const ParamMap now = h->current_params();
    for (const auto& spec : h->spec().params) {
      auto it = now.find(spec.name);
      if (it == now.end()) continue;
      msg::NodeParameter p;
      p.name(spec.name);
      p.type(std::string(param_type_name(spec.type)));
      p.value(format_param(it->second));
      p.unit(spec.unit);
      p.changeable(spec.changeable && h->param_changes != nullptr);
      n.parameters().push_back(std::move(p));
    }
    {
      std::lock_guard<std::mutex> lock(h->counters_mutex);
      for (const auto& [name, v] : h->counters) {
        msg::NodeCounter c;
        c.name(name);
        c.value(v->load());
        n.counters().push_back(std::move(c));
      }
    }
    s.nodes().push_back(std::move(n));
  }
  state_->write(&s);
}

void Introspection::on_requests() {
  msg::ParameterRequest r;
  SampleInfo info;
  while (requests_->take(&r, info)) {
    if (!r.graph().empty() && r.graph() != impl_.graph_name()) continue;
    const bool here = std::any_of(impl_.hosts.begin(), impl_.hosts.end(),
                                  [&](const auto& h) { return h->name() == r.node(); });
    if (!here) continue;  // another process's component
    auto replies = replies_;
    const std::string graph = impl_.graph_name();
    // Runs on the component's strand; this object outlives every strand (Process::stop).
    process_.change_parameter(r.node(), r.name(), r.value(),
                              [this, replies, r, graph](const ParameterChange& c) {
                                msg::ParameterReply out;
                                set_stamp(out.header(), stamp_ns(r.header()));
                                out.request_id(r.request_id());
                                out.graph(graph);
                                out.node(r.node());
                                out.name(r.name());
                                out.accepted(c.accepted);
                                out.reason(c.reason);
                                out.value(c.value);
                                replies->write(&out);
                                if (c.accepted) {
                                  {
                                    std::lock_guard<std::mutex> lock(mutex_);
                                    state_due_ = true;
                                  }
                                  cv_.notify_all();
                                }
                              });
  }
}

}  // namespace hubot

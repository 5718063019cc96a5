// The component test harness.
#include "hubot/runtime/testing/harness.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/catalog.hpp"

namespace hubot::testing {

int isolated_domain() {
  static const int domain = [] {
    // Hold an exclusive lock per domain for the life of the process; the first free wins.
    for (int d = 100; d <= 232; ++d) {
      const std::string path = "/tmp/hubot-test-domain-" + std::to_string(d) + ".lock";
      const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd stays open: lock held
      ::close(fd);
    }
    throw std::runtime_error("no free DDS domain in [100, 232] for an isolated test");
  }();
  return domain;
}

namespace detail {

std::vector<std::uint8_t> serialize(const std::string& type, const void* sample) {
  const TypeInfo* info = find_type(type);
  if (!info) throw std::logic_error("type " + type + " is not registered");
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support(info->create_support());
  const std::uint32_t size = support->getSerializedSizeProvider(const_cast<void*>(sample))();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  if (!support->serialize(const_cast<void*>(sample), &payload))
    throw std::runtime_error("cannot serialize a sample of " + type);
  return {payload.data, payload.data + payload.length};
}

std::vector<std::uint8_t> with_field(const std::string& type, const std::vector<std::uint8_t>& cdr,
                                     const std::string& path, const std::string& yaml_scalar) {
  const auto& lib = type_library();
  YAML::Node root = cdr::decode(lib, type, cdr.data(), cdr.size());
  // Walk "a.b[2].c": maps by key, lists by index.
  std::size_t i = 0;
  std::vector<std::pair<bool, std::string>> steps;  // (is_index, key)
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
      continue;
    }
    if (path[i] == '[') {
      const auto end = path.find(']', i);
      if (end == std::string::npos) throw std::invalid_argument("bad field path '" + path + "'");
      steps.emplace_back(true, path.substr(i + 1, end - i - 1));
      i = end + 1;
      continue;
    }
    const auto end = path.find_first_of(".[", i);
    steps.emplace_back(false,
                       path.substr(i, end == std::string::npos ? std::string::npos : end - i));
    i = end == std::string::npos ? path.size() : end;
  }
  if (steps.empty()) throw std::invalid_argument("empty field path");
  YAML::Node cur;
  cur.reset(root);  // yaml-cpp: reset() rebinds, assignment would overwrite
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const auto& [is_index, key] = steps[s];
    const bool last = s + 1 == steps.size();
    if (is_index) {
      const auto idx = std::stoul(key);
      if (!cur.IsSequence() || idx >= cur.size())
        throw std::invalid_argument("field path '" + path + "': no element [" + key + "]");
      if (last)
        cur[idx] = yaml_scalar;
      else
        cur.reset(cur[idx]);
    } else {
      if (!cur.IsMap() || !cur[key])
        throw std::invalid_argument("field path '" + path + "': no field '" + key + "' in " + type);
      if (last)
        cur[key] = yaml_scalar;
      else
        cur.reset(cur[key]);
    }
  }
  return cdr::encode(lib, type, root);
}

}  // namespace detail

std::string Harness::single_component_graph(const Catalog& catalog, const std::string& type,
                                            const std::string& params_yaml,
                                            const std::string& name) {
  const PluginInfo* plugin = catalog.find(type);
  if (!plugin)
    throw std::invalid_argument("unknown component type '" + type +
                                "' (available: " + catalog.type_list() + ")");
  // The component's own parameters, and those of a graph-level section (the teleoperation
  // geometry), which go there.
  const YAML::Node given = YAML::Load(params_yaml);
  YAML::Node params(YAML::NodeType::Map);
  std::map<std::string, YAML::Node> sections;
  if (given.IsMap())
    for (const auto& kv : given) {
      const auto key = kv.first.as<std::string>();
      const ParamSpec* ps = plugin->spec.find_param(key);
      if (ps && !ps->section.empty())
        sections[ps->section][key] = kv.second;
      else
        params[key] = kv.second;
    }
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "graph" << YAML::Value << "harness";
  for (const auto& [section, values] : sections)
    out << YAML::Key << section << YAML::Value << values;
  out << YAML::Key << "external" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : plugin->spec.ports)
    if (p.direction == PortDirection::kInput) out << p.topic;
  out << YAML::EndSeq;
  out << YAML::Key << "components" << YAML::Value << YAML::BeginSeq << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << name;
  out << YAML::Key << "type" << YAML::Value << type;
  out << YAML::Key << "params" << YAML::Value << params;
  out << YAML::EndMap << YAML::EndSeq << YAML::EndMap;
  return out.c_str();
}

bool realtime_scheduling_allowed() {
  bool ok = false;
  std::thread([&ok] { ok = become_realtime(); }).join();  // a thread of its own: asking changes it
  return ok;
}

Harness::Harness(const std::string& type, const std::string& params_yaml, const std::string& name) {
  catalog_ = std::make_unique<Catalog>(Catalog::load());
  load(single_component_graph(*catalog_, type, params_yaml, name));
}

std::unique_ptr<Harness> Harness::on_wall_clock(const std::string& type,
                                                const std::string& params_yaml,
                                                const std::string& name) {
  std::unique_ptr<Harness> h(new Harness());
  h->catalog_ = std::make_unique<Catalog>(Catalog::load());
  h->load(single_component_graph(*h->catalog_, type, params_yaml, name), ClockKind::kWall);
  return h;
}

std::unique_ptr<Harness> Harness::from_graph(const std::string& graph_yaml) {
  std::unique_ptr<Harness> h(new Harness());
  h->catalog_ = std::make_unique<Catalog>(Catalog::load());
  h->load(graph_yaml);
  return h;
}

Harness::~Harness() {
  if (process_) process_->stop();
  keep_.clear();
}

void Harness::load(const std::string& graph_yaml, ClockKind clock) {
  graph_ = check_graph_text(graph_yaml, "<harness graph>", {}, *catalog_);
  if (!graph_.ok()) {
    std::string all;
    for (const auto& p : graph_.problems) all += p.str() + "\n";
    throw std::invalid_argument(all);
  }
  ProcessOptions o{isolated_domain(), clock,      "hubot-harness", graph_topics(graph_),
                   "<harness graph>", graph_yaml, "hubot-harness"};
  process_ = std::make_unique<Process>(o);
  for (const auto& rc : graph_.components) process_->add(rc);
}

const ResolvedPort* Harness::find_port(const std::string& topic, PortDirection dir) const {
  for (const auto& rc : graph_.components)
    for (const auto& p : rc.ports)
      if (p.topic == topic && p.spec.direction == dir) return &p;
  return nullptr;
}

std::shared_ptr<DdsWriter> Harness::make_writer(const std::string& topic, const std::string& type) {
  const ResolvedPort* port = find_port(topic, PortDirection::kInput);
  if (!port) throw std::invalid_argument("no component subscribes to '" + topic + "'");
  if (port->spec.type != type)
    throw std::invalid_argument("topic '" + topic + "' carries " + port->spec.type + ", not " +
                                type);
  QosProfile q = port->qos;
  q.single_writer = false;
  return process_->dds().create_writer(topic, type, q);
}

std::shared_ptr<DdsWriter> Harness::make_foreign_writer(const std::string& topic,
                                                        const std::string& type,
                                                        const std::string& identity) {
  const ResolvedPort* port = find_port(topic, PortDirection::kInput);
  if (!port) port = find_port(topic, PortDirection::kOutput);
  if (!port) throw std::invalid_argument("no component reads or writes '" + topic + "'");
  if (port->spec.type != type)
    throw std::invalid_argument("topic '" + topic + "' carries " + port->spec.type + ", not " +
                                type);
  return process_->dds().create_writer(topic, type, port->qos, identity);
}

std::unique_ptr<DdsReader> Harness::make_reader(const std::string& topic, const std::string& type,
                                                std::function<void()> on_data) {
  const ResolvedPort* port = find_port(topic, PortDirection::kOutput);
  if (!port) throw std::invalid_argument("no component publishes '" + topic + "'");
  if (port->spec.type != type)
    throw std::invalid_argument("topic '" + topic + "' carries " + port->spec.type + ", not " +
                                type);
  QosProfile q = port->qos;
  q.depth = 100000;  // a probe keeps everything
  q.deadline = std::chrono::nanoseconds(0);
  return process_->dds().create_reader(topic, type, q, std::move(on_data));
}

void Harness::advance(std::chrono::nanoseconds dt) {
  if (process_->simulated())
    process_->advance(dt);
  else
    process_->run(dt);
}
std::chrono::nanoseconds Harness::now() const { return process_->now(); }

ParameterChange Harness::set_parameter(const std::string& name, const std::string& yaml_value,
                                       const std::string& component) {
  if (!process_->simulated())
    throw std::logic_error("Harness::set_parameter needs the simulated clock");
  advance(std::chrono::nanoseconds(0));  // started: the component's strand takes work
  std::optional<ParameterChange> out;
  process_->change_parameter(component, name, yaml_value,
                             [&out](const ParameterChange& c) { out = c; });
  if (!out)
    throw std::logic_error("Harness::set_parameter: the component's strand did not run the change");
  return *out;
}

}  // namespace hubot::testing

// Parameters changed while the graph runs (`hubot param set`): checked as the graph file's
// values are, then handed to the component on its strand, which takes them or says why not.
#include <yaml-cpp/yaml.h>

#include "host.hpp"

namespace hubot {

void ParamChangeSource::process() {
  for (auto& c : take()) {
    ParameterChange out;
    run_callback([&] {
      try {
        out.reason = callback(c.name, c.value);
      } catch (const std::exception& e) {  // a refusal, never a failure of the launch
        out.reason = e.what();
      }
    });
    out.accepted = out.reason.empty();
    if (out.accepted) {
      host->took_param(c.name, c.value);
      host->logger().info("parameter '{}' is now {}", c.name, format_param(c.value));
    } else {
      host->logger().warn("parameter '{}' stays as it was: {}", c.name, out.reason);
    }
    const auto now = host->current_params();
    if (auto it = now.find(c.name); it != now.end()) out.value = format_param(it->second);
    c.done(out);
  }
}

void Context::on_parameter_change(
    std::function<std::string(const std::string& name, const ParamValue& value)> callback) {
  if (host_.proc().started)
    throw std::logic_error("component '" + host_.name() +
                           "': on_parameter_change is set in the constructor or on_start");
  if (!host_.param_changes)
    host_.param_changes = host_.adopt(std::make_unique<ParamChangeSource>());
  host_.param_changes->callback = std::move(callback);
}

void Process::change_parameter(const std::string& component, const std::string& name,
                               const std::string& yaml_value,
                               std::function<void(const ParameterChange&)> done) {
  ComponentHost* host = nullptr;
  auto refuse = [&](const std::string& why) {
    ParameterChange c;
    c.reason = why;
    if (host) {  // the value in force stays
      const auto now = host->current_params();
      if (auto it = now.find(name); it != now.end()) c.value = format_param(it->second);
    }
    done(c);
  };
  for (auto& h : impl_->hosts)
    if (h->name() == component) host = h.get();
  if (!host) return refuse("no component '" + component + "' in this process");
  const ParamSpec* spec = host->spec().find_param(name);
  if (spec && !spec->section.empty())
    return refuse("parameter '" + name + "' of '" + component + "' is the graph's own (its '" +
                  spec->section + ":' section), set at launch only");
  if (!spec) {
    std::string known;
    for (const auto& p : host->spec().params)
      if (p.section.empty()) known += (known.empty() ? "" : ", ") + p.name;
    return refuse("component '" + component + "' (" + host->type() + ") has no parameter '" + name +
                  "' (its parameters: " + (known.empty() ? "none" : known) + ")");
  }
  if (!spec->changeable || !host->param_changes) {
    std::string changeable;
    for (const auto& p : host->spec().params)
      if (p.changeable) changeable += (changeable.empty() ? "" : ", ") + p.name;
    return refuse("parameter '" + name + "' of '" + component +
                  "' is set at launch only (changeable while running: " +
                  (changeable.empty() ? "none" : changeable) + ")");
  }
  YAML::Node node;
  try {
    node = YAML::Load(yaml_value);
  } catch (const YAML::Exception& e) {
    return refuse("'" + yaml_value + "' is not YAML: " + e.msg);
  }
  std::string error;
  const auto value = parse_param(*spec, node, error);
  if (!value) return refuse("parameter '" + name + "' of '" + component + "' " + error);
  host->param_changes->post({name, *value, std::move(done)});
}

ParamMap Process::parameters(const std::string& component) const {
  for (const auto& h : impl_->hosts)
    if (h->name() == component) return h->current_params();
  return {};
}

}  // namespace hubot

// The Foxglove WebSocket protocol's messages and a client's session (protocol.hpp).
#include "hubot/live/protocol.hpp"

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>

namespace hubot::live {

using nlohmann::json;

namespace {

json value_json(const ParameterValue& v) {
  return std::visit([](const auto& x) { return json(x); }, v);
}

template <class T>
void put_le(std::string& out, std::size_t at, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out[at + i] = static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff);
}

/// A request's numbers: unsigned 32-bit integers only.
std::optional<std::uint32_t> id_of(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number_unsigned() ||
      j[key].get<std::uint64_t>() > 0xffffffffu)
    return std::nullopt;
  return j[key].get<std::uint32_t>();
}

}  // namespace

std::string server_info(const std::string& name, const std::vector<std::string>& capabilities,
                        const std::map<std::string, std::string>& metadata,
                        const std::string& session_id) {
  return json{{"op", "serverInfo"},           {"name", name},
              {"capabilities", capabilities}, {"supportedEncodings", json::array()},
              {"metadata", metadata},         {"sessionId", session_id}}
      .dump();
}

std::string advertise(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string unadvertise(const std::vector<std::uint32_t>& channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

std::string status(StatusLevel level, const std::string& message) {
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump();
}

std::string parameter_values(const std::vector<Parameter>& parameters,
                             const std::optional<std::string>& request_id) {
  json list = json::array();
  for (const auto& p : parameters) {
    json e = {{"name", p.name}, {"value", value_json(p.value)}};
    if (std::holds_alternative<double>(p.value)) e["type"] = "float64";
    if (std::holds_alternative<std::vector<double>>(p.value)) e["type"] = "float64_array";
    list.push_back(std::move(e));
  }
  json j = {{"op", "parameterValues"}, {"parameters", list}};
  if (request_id) j["id"] = *request_id;
  return j.dump();
}

void message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                  const std::uint8_t* payload, std::size_t size, std::string& out) {
  out.resize(1 + 4 + 8 + size);
  out[0] = 0x01;
  put_le(out, 1, subscription_id);
  put_le(out, 5, receive_time_ns);
  if (size) std::memcpy(&out[13], payload, size);
}

void time_data(std::uint64_t time_ns, std::string& out) {
  out.resize(1 + 8);
  out[0] = 0x02;
  put_le(out, 1, time_ns);
}

std::vector<std::string> Session::handle(std::string_view text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return {status(StatusLevel::kError, "a text message must be a JSON object, not '" +
                                            std::string(text.substr(0, 80)) + "'")};
  if (!j.contains("op") || !j["op"].is_string())
    return {status(StatusLevel::kError, "a text message needs a string 'op'")};
  const std::string op = j["op"];
  std::vector<std::string> out;
  if (op == "subscribe") {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array())
      return {status(StatusLevel::kError,
                     "subscribe: 'subscriptions' must be an array of {id, channelId}")};
    for (const auto& s : j["subscriptions"]) {
      const auto id = id_of(s, "id");
      const auto channel = id_of(s, "channelId");
      if (!id || !channel) {
        out.push_back(
            status(StatusLevel::kError,
                   "subscribe: each subscription needs an unsigned 'id' and 'channelId', not " +
                       s.dump()));
        continue;
      }
      const bool offered = std::any_of(channels_->begin(), channels_->end(),
                                       [&](const Channel& c) { return c.id == *channel; });
      if (!offered) {
        out.push_back(
            status(StatusLevel::kError, "subscribe: no channel " + std::to_string(*channel)));
      } else if (by_subscription_.count(*id)) {
        out.push_back(status(StatusLevel::kError,
                             "subscribe: subscription id " + std::to_string(*id) + " is in use"));
      } else if (by_channel_.count(*channel)) {
        out.push_back(status(StatusLevel::kError, "subscribe: channel " + std::to_string(*channel) +
                                                      " is already subscribed"));
      } else {
        by_subscription_[*id] = *channel;
        by_channel_[*channel] = *id;
      }
    }
  } else if (op == "unsubscribe") {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array())
      return {status(StatusLevel::kError,
                     "unsubscribe: 'subscriptionIds' must be an array of numbers")};
    for (const auto& s : j["subscriptionIds"]) {
      if (!s.is_number_unsigned() || !by_subscription_.count(s.get<std::uint32_t>())) {
        out.push_back(status(StatusLevel::kWarning, "unsubscribe: no subscription " + s.dump()));
        continue;
      }
      const auto it = by_subscription_.find(s.get<std::uint32_t>());
      by_channel_.erase(it->second);
      by_subscription_.erase(it);
    }
  } else if (op == "getParameters") {
    std::optional<std::string> id;
    if (j.contains("id") && j["id"].is_string()) id = j["id"].get<std::string>();
    std::vector<std::string> names;
    if (j.contains("parameterNames") && j["parameterNames"].is_array())
      for (const auto& n : j["parameterNames"])
        if (n.is_string()) names.push_back(n);
    std::vector<Parameter> found;
    for (const auto& p : *parameters_)
      if (names.empty() || std::find(names.begin(), names.end(), p.name) != names.end())
        found.push_back(p);
    out.push_back(parameter_values(found, id));
  } else if (op == "setParameters") {
    out.push_back(status(
        StatusLevel::kError,
        "setParameters: the live view shows the graph's parameters read-only; they are set in the "
        "graph file or with --arg at launch"));
  } else {
    out.push_back(status(StatusLevel::kWarning, "'" + op + "' is not supported by this server"));
  }
  return out;
}

std::vector<std::string> Session::handle_binary(const std::uint8_t*, std::size_t) {
  return {status(StatusLevel::kError, "this server takes no binary messages (no clientPublish)")};
}

std::optional<std::uint32_t> Session::subscription_of(std::uint32_t channel_id) const {
  const auto it = by_channel_.find(channel_id);
  if (it == by_channel_.end()) return std::nullopt;
  return it->second;
}

bool Session::admit(std::uint64_t buffered, std::uint64_t limit) {
  if (buffered > limit) {
    ++dropped_;
    return false;
  }
  ++sent_;
  return true;
}

}  // namespace hubot::live

// The Foxglove WebSocket protocol (subprotocol `foxglove.websocket.v1`), the server's side, as
// plain C++: the messages a server sends, and one client's session — what it subscribed to,
// what it asked, and the samples dropped when it reads too slowly. No socket here: the
// transport (server.hpp) moves the texts and frames this makes. JSON stays out of the header,
// and so does C++20: the transport is built as C++17 (Debian's websocketpp 0.8 does not parse
// as C++20), so bytes are a pointer and a size here.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace hubot::live {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// A topic the server offers.
struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding = "cdr";
  std::string schema_name;  ///< the DDS type name, "hubot::msg::RobotState"
  std::string schema;       ///< its self-contained IDL text
  std::string schema_encoding = "omgidl";
};

/// A parameter's value as the protocol carries it.
using ParameterValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>,
                                    std::vector<std::string>>;
struct Parameter {
  std::string name;  ///< "<component>.<parameter>"
  ParameterValue value;
};

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

/// Text messages of the server.
std::string server_info(const std::string& name, const std::vector<std::string>& capabilities,
                        const std::map<std::string, std::string>& metadata,
                        const std::string& session_id);
std::string advertise(const std::vector<Channel>& channels);
std::string unadvertise(const std::vector<std::uint32_t>& channel_ids);
std::string status(StatusLevel level, const std::string& message);
std::string parameter_values(const std::vector<Parameter>& parameters,
                             const std::optional<std::string>& request_id);

/// Binary messages of the server, written into `out` (reused: no allocation once it is large
/// enough). Integers little-endian, as the protocol says.
void message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                  const std::uint8_t* payload, std::size_t size, std::string& out);
void time_data(std::uint64_t time_ns, std::string& out);

/// What one client asked, and what the server answers it.
class Session {
 public:
  /// `channels`: what the server offers (ids to channels); `parameters`: the values it reads
  /// out (read-only: a set is refused with the reason).
  Session(const std::vector<Channel>* channels, const std::vector<Parameter>* parameters)
      : channels_(channels), parameters_(parameters) {}

  /// Handles one text message; returns the texts to send back (status messages for what is
  /// refused, each naming the request and why; parameter values when asked). Never throws.
  std::vector<std::string> handle(std::string_view text);
  /// Binary messages from the client: this server takes none (no clientPublish).
  std::vector<std::string> handle_binary(const std::uint8_t* data, std::size_t size);

  /// The client's subscription to a channel, if it has one.
  std::optional<std::uint32_t> subscription_of(std::uint32_t channel_id) const;
  std::size_t subscriptions() const { return by_channel_.size(); }

  /// A sample for a subscribed channel, when `buffered` bytes already wait to go to this
  /// client: false — and counted as dropped — once they exceed `limit`. The slow client loses
  /// samples; the graph never waits for it.
  bool admit(std::uint64_t buffered, std::uint64_t limit);
  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t sent() const { return sent_; }

 private:
  const std::vector<Channel>* channels_;
  const std::vector<Parameter>* parameters_;
  std::map<std::uint32_t, std::uint32_t> by_subscription_;  // subscription id -> channel id
  std::map<std::uint32_t, std::uint32_t> by_channel_;       // channel id -> subscription id
  std::uint64_t dropped_ = 0, sent_ = 0;
};

}  // namespace hubot::live

// `hubot view`: the topics of the graphs running on a domain, live, over the Foxglove WebSocket
// protocol — the foxglove_bridge component run alone, as `bag record` runs the recorder.
#include <yaml-cpp/yaml.h>

#include "commands.hpp"

namespace hubot::cli {

int view(const ViewOptions& o) {
  YAML::Node params;
  params["address"] = o.address;
  params["port"] = o.port;
  params["max_buffered_mb"] = o.max_buffered_mb;
  return run_alone("view", "foxglove_bridge", params, o.domain, o.duration_s,
                   "serving the domain's topics on ws://" + o.address + ":" +
                       std::to_string(o.port) +
                       " (Foxglove or Lichtblick: open a connection, Foxglove WebSocket)",
                   o.security);
}

}  // namespace hubot::cli

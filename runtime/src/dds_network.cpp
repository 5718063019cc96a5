// How a participant finds the others (multicast, or a discovery server it uses or is) and
// how it is secured (DDS Security's builtin plugins on the graph's files).
#include "dds_network.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/config.h>
#include <fastrtps/utils/IPLocator.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace hubot {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

namespace {

frtps::Locator_t udp_locator(const std::string& address, int port) {
  frtps::Locator_t l;
  if (!frtps::IPLocator::setIPv4(l, address))
    throw std::invalid_argument("'" + address + "' is not an IPv4 address");
  l.port = static_cast<std::uint32_t>(port);
  return l;
}

frtps::GuidPrefix_t server_prefix(int id) {
  frtps::GuidPrefix_t p;
  if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(id, p))
    throw std::invalid_argument("discovery server id " + std::to_string(id) +
                                " has no default GUID prefix");
  return p;
}

}  // namespace

namespace dds_detail {

/// Discovery by the graph's server, or as this participant's server.
void apply_discovery(fdds::DomainParticipantQos& pqos, const NetworkOptions& n) {
  if (!n.discovery_server) return;
  auto& d = pqos.wire_protocol().builtin.discovery_config;
  const auto& s = *n.discovery_server;
  if (n.serve) {
    d.discoveryProtocol = frtps::DiscoveryProtocol_t::SERVER;
    pqos.wire_protocol().prefix = server_prefix(s.id);
    pqos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(
        udp_locator(s.address, s.port));
    return;
  }
  d.discoveryProtocol =
      n.observer ? frtps::DiscoveryProtocol_t::SUPER_CLIENT : frtps::DiscoveryProtocol_t::CLIENT;
  frtps::RemoteServerAttributes server;
  server.guidPrefix = server_prefix(s.id);
  server.metatrafficUnicastLocatorList.push_back(udp_locator(s.address, s.port));
  d.m_DiscoveryServers.push_back(server);
}

/// The builtin plugins of DDS Security on `security`'s files.
void apply_security(fdds::DomainParticipantQos& pqos, const SecurityOptions& s) {
  if (!s.enabled()) return;
  auto& p = pqos.properties().properties();
  auto file = [](const std::string& path) { return "file://" + path; };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(s.ca_certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(s.certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(s.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                 file(s.permissions_ca.empty() ? s.ca_certificate : s.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(s.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(s.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace dds_detail

std::string secure_discovery_server_unsupported() {
  if (FASTRTPS_VERSION_MAJOR > 2 || (FASTRTPS_VERSION_MAJOR == 2 && FASTRTPS_VERSION_MINOR >= 10))
    return {};
  return "Fast DDS " + std::to_string(FASTRTPS_VERSION_MAJOR) + "." +
         std::to_string(FASTRTPS_VERSION_MINOR) +
         " cannot secure discovery through a discovery server (that came with Fast DDS 2.10): a "
         "secured graph "
         "discovers by multicast (no discovery server)";
}

NetworkOptions NetworkOptions::from_environment() {
  NetworkOptions n;
  const char* env = std::getenv("ROS_DISCOVERY_SERVER");
  if (!env || !*env) return n;
  std::string v = env;
  // ROS 2 lists servers by id, ';'-separated; the first non-empty one is the server's id.
  int id = 0;
  std::string entry;
  for (std::size_t start = 0;; ++id) {
    const auto end = v.find(';', start);
    entry = v.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!entry.empty() || end == std::string::npos) break;
    start = end + 1;
  }
  NetworkOptions::Server s;
  s.id = id;
  const auto colon = entry.find(':');
  s.address = entry.substr(0, colon);
  if (colon != std::string::npos) {
    const std::string port = entry.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end || p < 1 || p > 65535)
      throw std::invalid_argument("ROS_DISCOVERY_SERVER='" + v + "': port '" + port +
                                  "' is not in [1, 65535]");
    s.port = static_cast<int>(p);
  }
  in_addr a{};
  if (inet_pton(AF_INET, s.address.c_str(), &a) != 1)
    throw std::invalid_argument("ROS_DISCOVERY_SERVER='" + v + "': '" + s.address +
                                "' is not an IPv4 address (ADDRESS[:PORT])");
  n.discovery_server = s;
  n.observer = true;
  return n;
}

}  // namespace hubot

// Discovery and security of a participant (dds_network.cpp). Internal to the runtime.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "hubot/runtime/dds.hpp"

namespace hubot::dds_detail {

/// Discovery by the graph's server, or as this participant's server (nothing: multicast).
void apply_discovery(eprosima::fastdds::dds::DomainParticipantQos& pqos, const NetworkOptions& n);
/// The builtin plugins of DDS Security on `security`'s files (nothing if not enabled).
void apply_security(eprosima::fastdds::dds::DomainParticipantQos& pqos, const SecurityOptions& s);

}  // namespace hubot::dds_detail

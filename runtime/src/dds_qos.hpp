// Hubot's QoS profiles in Fast DDS's terms and back, and the identities a participant and a
// writer announce. Internal to the runtime (dds.cpp).
#pragma once

#include <fastdds/rtps/common/Guid.h>

#include <chrono>
#include <cstdint>
#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/qos.hpp"

namespace hubot::dds_detail {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

inline fdds::ReliabilityQosPolicyKind reliability(const QosProfile& q) {
  return q.reliability == QosProfile::Reliability::kReliable ? fdds::RELIABLE_RELIABILITY_QOS
                                                             : fdds::BEST_EFFORT_RELIABILITY_QOS;
}
inline fdds::DurabilityQosPolicyKind durability(const QosProfile& q) {
  return q.durability == QosProfile::Durability::kTransientLocal
             ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
             : fdds::VOLATILE_DURABILITY_QOS;
}
inline eprosima::fastrtps::Duration_t duration(std::chrono::nanoseconds d) {
  eprosima::fastrtps::Duration_t out;
  out.seconds = static_cast<std::int32_t>(d.count() / 1000000000);
  out.nanosec = static_cast<std::uint32_t>(d.count() % 1000000000);
  return out;
}

template <class Q>
void apply(Q& qos, const QosProfile& p) {
  qos.reliability().kind = reliability(p);
  qos.durability().kind = durability(p);
  if (p.history == QosProfile::History::kKeepAll) {
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  } else {
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = p.depth;
  }
  if (p.deadline.count() > 0) qos.deadline().period = duration(p.deadline);
}

inline std::uint64_t hash_guid(const frtps::GUID_t& g) {
  std::uint64_t h = 1469598103934665603ULL;
  for (auto b : g.guidPrefix.value) h = (h ^ b) * 1099511628211ULL;
  for (auto b : g.entityId.value) h = (h ^ b) * 1099511628211ULL;
  return h;
}

/// What a closed world's participant announces in its user data, before its graph and topics.
constexpr const char* kClosedWorld = "hubot.closed_world\n";

inline std::uint64_t hash_prefix(const frtps::GuidPrefix_t& p) {
  std::uint64_t h = 1469598103934665603ULL;
  for (auto b : p.value) h = (h ^ b) * 1099511628211ULL;
  return h;
}

constexpr std::string_view kIdentityTag = "hubot-writer:";

/// The identity a writer announced in its user data, or its participant for a writer that
/// announces none (another DDS application).
inline std::string announced_identity(const std::vector<frtps::octet>& data,
                                      const frtps::GUID_t& guid) {
  const std::string s(data.begin(), data.end());
  if (s.rfind(kIdentityTag, 0) == 0 && s.size() > kIdentityTag.size())
    return s.substr(kIdentityTag.size());
  std::ostringstream o;
  o << "a writer of participant " << guid.guidPrefix << " (no Hubot identity)";
  return o.str();
}

template <class QosT>
QosProfile profile_from(const QosT& q) {
  QosProfile p;
  p.reliability = q.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS
                      ? QosProfile::Reliability::kReliable
                      : QosProfile::Reliability::kBestEffort;
  p.durability = q.m_durability.kind == fdds::VOLATILE_DURABILITY_QOS
                     ? QosProfile::Durability::kVolatile
                     : QosProfile::Durability::kTransientLocal;
  const auto& d = q.m_deadline.period;
  if (d != eprosima::fastrtps::c_TimeInfinite)
    p.deadline =
        std::chrono::nanoseconds(static_cast<std::int64_t>(d.seconds) * 1000000000 + d.nanosec);
  return p;
}

inline void fill_info(const fdds::SampleInfo& si, SampleInfo& info) {
  info.source_time = std::chrono::nanoseconds(
      static_cast<std::int64_t>(si.source_timestamp.seconds()) * 1000000000 +
      si.source_timestamp.nanosec());
  info.writer_id = hash_guid(si.sample_identity.writer_guid());
  info.sequence = static_cast<std::uint64_t>(si.sample_identity.sequence_number().to64long());
}

}  // namespace hubot::dds_detail

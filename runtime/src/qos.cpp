// Built-in QoS profiles and the request-offered compatibility rules.
#include "hubot/runtime/qos.hpp"

#include <sstream>

namespace hubot {

const std::map<std::string, QosProfile>& builtin_qos_profiles() {
  static const std::map<std::string, QosProfile> profiles = [] {
    using R = QosProfile::Reliability;
    using D = QosProfile::Durability;
    std::map<std::string, QosProfile> m;
    QosProfile sensor;
    sensor.reliability = R::kBestEffort;
    sensor.depth = 10;
    m["sensor"] = sensor;
    QosProfile command;
    command.depth = 1;
    command.deadline = std::chrono::milliseconds(100);
    command.single_writer = true;
    m["command"] = command;
    QosProfile latched;
    latched.durability = D::kTransientLocal;
    latched.depth = 1;
    m["latched"] = latched;
    m["default"] = QosProfile{};
    return m;
  }();
  return profiles;
}

namespace {
std::string name(QosProfile::Reliability r) {
  return r == QosProfile::Reliability::kReliable ? "reliable" : "best_effort";
}
std::string name(QosProfile::Durability d) {
  return d == QosProfile::Durability::kTransientLocal ? "transient_local" : "volatile";
}
std::string ms(std::chrono::nanoseconds d) {
  std::ostringstream s;
  s << static_cast<double>(d.count()) / 1e6 << " ms";
  return s.str();
}
}  // namespace

std::optional<std::string> qos_incompatibility(const QosProfile& offered,
                                               const QosProfile& requested) {
  if (offered.reliability < requested.reliability)
    return "offers " + name(offered.reliability) + " but the reader requests " +
           name(requested.reliability);
  if (offered.durability < requested.durability)
    return "offers " + name(offered.durability) + " but the reader requests " +
           name(requested.durability);
  if (requested.deadline.count() > 0 &&
      (offered.deadline.count() == 0 || offered.deadline > requested.deadline))
    return "offers a deadline of " +
           (offered.deadline.count() == 0 ? std::string("none") : ms(offered.deadline)) +
           " but the reader requests " + ms(requested.deadline);
  return std::nullopt;
}

std::string describe(const QosProfile& q) {
  std::ostringstream s;
  s << name(q.reliability) << ", " << name(q.durability) << ", ";
  if (q.history == QosProfile::History::kKeepAll)
    s << "keep_all";
  else
    s << "keep_last " << q.depth;
  if (q.deadline.count() > 0) s << ", deadline " << ms(q.deadline);
  if (q.single_writer) s << ", single writer";
  return s.str();
}

}  // namespace hubot

// hubot security init | check: the keys folder of a secured graph, its permissions generated
// from the graph (each process may publish what its components write and subscribe to what
// they read, nothing else), and the checks a launch makes before any participant exists.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include "commands.hpp"
#include "hubot/core/files.hpp"
#include "hubot/core/output_folder.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/process.hpp"
#include "hubot/security/keystore.hpp"

namespace hubot::cli {

std::string identity_of(const std::string& host, const std::string& process) {
  return host + "." + process;
}

security::Plan security_plan(const CheckedGraph& g, std::vector<std::string>& problems) {
  std::map<std::string, security::Grant> grants;
  const auto topics = graph_topics(g);
  for (const auto& rc : g.components) {
    const std::string name = identity_of(rc.entry->host, rc.entry->process);
    auto& grant = grants[name];
    grant.name = name;
    for (const auto& p : rc.ports)
      (p.spec.direction == PortDirection::kOutput ? grant.publish : grant.subscribe)
          .insert(p.topic);
    if (!rc.plugin) continue;
    const auto& spec = rc.plugin->spec;
    if (spec.reads_topics)
      for (const auto& t : topics)
        if (spec.reads_topics(rc.params, t.topic)) grant.subscribe.insert(t.topic);
    if (spec.writes_topics) {
      if (const auto written = spec.writes_topics(rc.params))
        grant.publish.insert(written->begin(), written->end());
      else
        problems.push_back(
            rc.entry->mark.str() + ": component '" + rc.entry->full_name() +
            "' publishes topics known only when it runs; list them (its 'topics' parameter) so its "
            "permissions can name them");
    }
  }
  security::Plan plan;
  plan.domain = g.graph.domain;
  for (auto& [name, grant] : grants) plan.grants.push_back(std::move(grant));
  if (!g.graph.discovery.server_host.empty()) plan.grants.push_back({"discovery", {}, {}});
  // The tools' identities: one that only watches, one that may also press the pedals.
  plan.grants.push_back({"monitor", {}, {"*"}});
  plan.grants.push_back({"operator", {"console/pedals"}, {}});
  return plan;
}

SecurityOptions security_options(const std::string& keys, const std::string& identity) {
  const auto f = security::identity_files(keys, identity);
  return {identity, f.ca_certificate, f.certificate, f.private_key, f.governance, f.permissions,
          ""};
}

bool verify_security(const std::string& keys, const std::string& identity, int domain) {
  try {
    security::verify_identity(security::identity_files(keys, identity), domain,
                              std::chrono::system_clock::now());
    return true;
  } catch (const security::Error& e) {
    std::cerr << "hubot: security: " << e.what() << "\n";
    return false;
  }
}

std::optional<SecurityOptions> tool_security(const std::string& keys, const std::string& identity,
                                             int domain) {
  std::string k = keys;
  if (k.empty())
    if (const char* e = std::getenv("HUBOT_SECURITY_KEYS")) k = e;
  if (k.empty()) return SecurityOptions{};
  if (!verify_security(k, identity, domain)) return std::nullopt;
  return security_options(k, identity);
}

namespace {

/// The graph, checked, on the wall clock; nullopt (and why) otherwise.
std::optional<CheckedGraph> wall_clock_graph(const std::string& file, const GraphArgs& args) {
  CheckedGraph g = check_graph_file(file, args, Catalog::load());
  for (const auto& p : g.problems) std::cerr << p.str() << "\n";
  if (!g.ok()) return std::nullopt;
  if (!g.graph.discovery.server_host.empty())
    if (const auto why = secure_discovery_server_unsupported(); !why.empty())
      std::cerr << file << ": warning: " << why << "; this graph names discovery server '"
                << g.graph.discovery.server_host << "', so its secured launch will be refused\n";
  if (g.graph.clock == ClockKind::kSimulated) {
    std::cerr
        << file
        << ": the graph is on the simulated clock, a closed process no other participant reaches; "
        << "secure the wall-clock graph (e.g. --arg CLOCK=wall)\n";
    return std::nullopt;
  }
  return g;
}

/// The graph's plan, or nullopt (and why) when the graph is not one to secure.
std::optional<std::pair<CheckedGraph, security::Plan>> graph_plan(const std::string& file,
                                                                  const GraphArgs& args) {
  auto g = wall_clock_graph(file, args);
  if (!g) return std::nullopt;
  std::vector<std::string> problems;
  auto plan = security_plan(*g, problems);
  for (const auto& p : problems) std::cerr << p << "\n";
  if (!problems.empty()) return std::nullopt;
  return std::make_pair(std::move(*g), std::move(plan));
}

void print_plan(const security::Plan& plan) {
  std::cout << "identities (domain " << plan.domain << "):\n";
  auto list = [](const std::set<std::string>& s) {
    std::string out;
    for (const auto& t : s) out += (out.empty() ? "" : ", ") + t;
    return out.empty() ? std::string("nothing") : out;
  };
  for (const auto& g : plan.grants)
    std::cout << "  " << g.name << ": publishes " << list(g.publish) << "; subscribes to "
              << list(g.subscribe) << "\n";
}

}  // namespace

int security_init(const std::string& file, const GraphArgs& args, const std::string& keys,
                  const std::string& ca, int days) {
  const auto gp = graph_plan(file, args);
  if (!gp) return 2;
  const auto& plan = gp->second;
  security::InitOptions o;
  o.ca = ca;
  o.days = days;
  // Keys are written only into a new or empty folder, one this command made, or a keystore that
  // is there already (its ca.cert.pem: one made before folders were marked): never into a folder
  // of someone else's files, where an existing governance or permissions file would be replaced.
  if (const std::string why = files::refuse_overwrite_in(keys, "hubot security init", true);
      !why.empty() &&
      !files::regular_file((std::filesystem::path(keys) / "ca.cert.pem").string())) {
    std::cerr << "hubot: security init: " << keys
              << ": is not a keystore (no ca.cert.pem) and was not made by hubot "
              << "security init; give a new or empty folder\n";
    return 2;
  }
  try {
    const auto r = security::init(keys, plan, o);
    if (const std::string why = files::mark_output_folder(keys, "hubot security init");
        !why.empty())
      std::cerr << "hubot: security init: " << why << "\n";
    std::cout << keys << ": " << r.created.size() << " files created, " << r.updated.size()
              << " updated, " << r.kept.size() << " unchanged\n";
    for (const auto& f : r.created) std::cout << "  created " << f << "\n";
    for (const auto& f : r.updated) std::cout << "  updated " << f << "\n";
    for (const auto& f : r.stale)
      std::cout
          << "  warning: " << f
          << " is not in the graph: delete it (its certificate stays valid until it expires)\n";
    print_plan(plan);
    if (ca.empty())
      std::cout << "The authority's key is " << keys
                << "/ca.key.pem: move it off the rig (docs/security.md), and give "
                << "--ca FOLDER to run init again.\n";
  } catch (const security::Error& e) {
    std::cerr << "hubot: security init: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int security_check(const std::string& file, const GraphArgs& args, const std::string& keys,
                   int warn_days) {
  const auto gp = graph_plan(file, args);
  if (!gp) return 2;
  const auto& [g, plan] = *gp;
  const auto findings = security::check(keys, plan, std::chrono::system_clock::now(), warn_days);
  int errors = 0, warnings = 0;
  for (const auto& f : findings) {
    std::cout << f.str() << "\n";
    ++(f.error ? errors : warnings);
  }
  std::cout << keys << ": " << (errors ? "NOT ready" : "ready") << " for graph '" << g.graph.name
            << "' (" << plan.grants.size() << " identities): " << errors << " errors, " << warnings
            << " warnings\n";
  return errors ? 1 : 0;
}

}  // namespace hubot::cli

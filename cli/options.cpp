#include "options.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace hubot::cli {

CLI::Validator finite(double min, double max, const std::string& what, bool closed) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != 0 || !std::isfinite(v) || v < min ||
            (!closed && v == min) || v > max) {
          std::ostringstream o;
          o << what << ": a number " << (closed ? "from " : "above ") << min << " to " << max
            << ", not '" << text << "'";
          return o.str();
        }
        return {};
      },
      what);
}

const CLI::Validator kSeconds = finite(0, 1e7, "seconds");
const CLI::Validator kSecondsOrZero = finite(0, 1e7, "seconds", true);
const CLI::Validator kHertz = finite(0, 1e6, "Hz");

const CLI::Validator kDigits(
    [](std::string& text) -> std::string {
      if (text.empty() || text.size() > 18 ||
          text.find_first_not_of("0123456789") != std::string::npos)
        return "a whole number from 0 to 999999999999999999, not '" + text + "'";
      return {};
    },
    "N");

void add_security(CLI::App* cmd, ToolSecurity& s, const std::string& default_identity) {
  s.identity = default_identity;
  if (const char* id = std::getenv("HUBOT_SECURITY_IDENTITY")) s.identity = id;
  cmd->add_option(
      "--security", s.keys,
      "DDS Security: the keys folder of 'hubot security init' (default $HUBOT_SECURITY_KEYS)");
  cmd->add_option(
      "--identity", s.identity,
      "the identity in the keys folder to join as (default $HUBOT_SECURITY_IDENTITY or " +
          default_identity + ")");
}

int default_domain() {
  if (const char* d = std::getenv("HUBOT_DOMAIN")) return std::atoi(d);
  return 0;
}

}  // namespace hubot::cli

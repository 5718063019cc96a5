// What the command line's options share: numbers checked as numbers (finite, in range), a
// tool's DDS Security options, the default domain.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "commands.hpp"

namespace hubot::cli {

/// A finite number in (min, max] (or [min, max] with `closed`): CLI11's PositiveNumber lets
/// NaN through, and prints the largest double in full as its bound.
CLI::Validator finite(double min, double max, const std::string& what, bool closed = false);

extern const CLI::Validator kSeconds;  // up to about 116 days
extern const CLI::Validator kSecondsOrZero;
extern const CLI::Validator kHertz;
/// A whole number written as digits only (a seed of -1 must not wrap to 2^64 - 1).
extern const CLI::Validator kDigits;

/// --security KEYS and --identity NAME, for a tool (docs/security.md).
void add_security(CLI::App* cmd, ToolSecurity& s, const std::string& default_identity = "monitor");

/// $HUBOT_DOMAIN, or 0.
int default_domain();

}  // namespace hubot::cli

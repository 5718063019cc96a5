// hubot: the command line of the Hubot framework. The commands and their options are wired in
// command_line.hpp; each one's work is a function of commands.hpp.
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "command_line.hpp"

namespace {

/// The deepest command given, and its name path ("hubot topic").
const CLI::App* given_command(const CLI::App& app, std::string& path) {
  const CLI::App* at = &app;
  path = "hubot";
  for (;;) {
    const auto given = at->get_subcommands();
    if (given.empty()) return at;
    at = given.front();
    path += " " + at->get_name();
  }
}

/// A command that needs a subcommand and was given none, or one it does not know: say which,
/// and list the valid ones (CLI11 says only "A subcommand is required").
bool explain_missing_subcommand(const CLI::App& app) {
  std::string path;
  const CLI::App* at = given_command(app, path);
  const auto subs = at->get_subcommands([](const CLI::App*) { return true; });
  if (subs.empty()) return false;
  std::string valid;
  for (const auto* s : subs) valid += (valid.empty() ? "" : ", ") + s->get_name();
  const auto rest = at->remaining();
  if (!rest.empty() && rest.front().rfind('-', 0) != 0)
    std::cerr << path << ": unknown command '" << rest.front() << "' (the commands: " << valid
              << ")\n";
  else
    std::cerr << path << ": give a command: " << valid << "\n";
  std::cerr << "Run '" << path << " --help' for more information.\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hubot::cli;
  CLI::App app{"Hubot: human-robot collaboration for bimanual robotic surgery"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(HUBOT_VERSION));
  CommandLine commands(app);

  // The shell's completion (scripts/hubot-completion.bash): not a command of its own.
  if (argc > 1 && std::string(argv[1]) == "__complete")
    return complete(app, {argv + 2, argv + argc}, default_domain());
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RequiredError& e) {
    if (!explain_missing_subcommand(app)) app.exit(e);
    return 2;
  } catch (const CLI::ExtrasError& e) {
    if (!explain_missing_subcommand(app)) app.exit(e);
    return 2;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 1;
  }
  return commands.status;
}

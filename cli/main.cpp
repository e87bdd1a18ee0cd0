// divitor: the operator's command line. Verbs register themselves (command.h).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli/command.h"
#include "core/error/error.h"
#include "core/version/version.h"

namespace divitor::cli {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> all;
  return all;
}

void usage(std::FILE* to) {
  std::fprintf(to, "usage: divitor VERB [ARGS...]\n\nverbs:\n");
  for (const auto& c : commands()) std::fprintf(to, "  %-16s %s\n", c.name.c_str(), c.summary.c_str());
  std::fprintf(to, "\n'divitor VERB --help' describes a verb; 'divitor --version' prints the version.\n");
}
}  // namespace

Registration::Registration(std::string name, std::string summary, CommandFn run) {
  registry().push_back({std::move(name), std::move(summary), std::move(run)});
}

const std::vector<Command>& commands() { return registry(); }

}  // namespace divitor::cli

int main(int argc, char** argv) {
  using namespace divitor::cli;
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (std::string(argv[1]) == "--version") {
    std::printf("%s\n", divitor::versionLine("divitor").c_str());
    return 0;
  }
  // A verb of two words ("archive backup") is matched before a one-word verb.
  std::string verb = argv[1];
  int first_arg = 2;
  if (argc >= 3) {
    const std::string two_words = verb + " " + argv[2];
    for (const auto& c : commands())
      if (c.name == two_words) {
        verb = two_words;
        first_arg = 3;
        break;
      }
  }
  const std::vector<std::string> args(argv + first_arg, argv + argc);
  for (const auto& c : commands()) {
    if (c.name != verb) continue;
    try {
      return c.run(args);
    } catch (const divitor::Error& e) {
      std::fprintf(stderr, "divitor %s: %s: %s\n", verb.c_str(), divitor::kindName(e.kind()), e.what());
      return divitor::exitCode(e.kind());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "divitor %s: internal error: %s\n", verb.c_str(), e.what());
      return 3;
    }
  }
  std::fprintf(stderr, "divitor: unknown verb '%s'\n", verb.c_str());
  usage(stderr);
  return 2;
}

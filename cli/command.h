#pragma once
// The divitor command's verbs. Each verb lives in its own file and registers itself:
//   static const divitor::cli::Registration reg{"inspect", "print the generic header", runInspect};
// A verb may be two words ("archive backup"), each such subcommand in its own file.
// A verb returns the process exit code: 0 success, 1 bad input, 2 usage error.
#include <functional>
#include <string>
#include <vector>

namespace divitor::cli {

using CommandFn = std::function<int(const std::vector<std::string>& args)>;

struct Command {
  std::string name, summary;
  CommandFn run;
};

struct Registration {
  Registration(std::string name, std::string summary, CommandFn run);
};

const std::vector<Command>& commands();

}  // namespace divitor::cli

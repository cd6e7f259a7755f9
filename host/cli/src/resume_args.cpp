// `thermomap map --resume DIR`: the killed run's own command line, read from its store.
#include <filesystem>

#include "cli/commands.hpp"
#include "host/mapping_run.hpp"

namespace thermomap::host {

std::size_t subcommandIndex(const std::vector<std::string>& args) {
  std::size_t i = 0;
  while (i < args.size()) {
    if (args[i] == "--device") i += 2;  // the global options before the subcommand
    else if (args[i] == "--validation" || args[i].rfind("--device=", 0) == 0) i += 1;
    else break;
  }
  return i;
}

std::vector<std::string> expandResume(const std::vector<std::string>& args) {
  const std::size_t i = subcommandIndex(args);
  if (i + 3 != args.size() || args[i] != "map" || args[i + 1] != "--resume") return args;
  std::vector<std::string> out(args.begin(), args.begin() + std::ptrdiff_t(i));
  for (const std::string& a : resumableMapCommand(args[i + 2])) out.push_back(a);
  out.push_back("--resume");
  out.push_back(args[i + 2]);
  return out;
}

}  // namespace thermomap::host

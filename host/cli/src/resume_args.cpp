// `thermomap map --resume DIR`: the killed run's own command line, read from its store.
#include <filesystem>

#include "cli/commands.hpp"
#include "core/error.hpp"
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
  const std::filesystem::path runDir = std::filesystem::absolute(args[i + 2]);
  const ResumableCommand command = resumableMapCommand(runDir);
  // The command's relative paths (the bag, the rig, the config) are from where it ran.
  if (!command.workingDirectory.empty()) {
    std::error_code ec;
    std::filesystem::current_path(command.workingDirectory, ec);
    if (ec)
      throw InputError(runDir.string() + ": the run's folder " + command.workingDirectory.string() +
                       " (its command's relative paths start there): " + ec.message());
  }
  std::vector<std::string> out(args.begin(), args.begin() + std::ptrdiff_t(i));
  out.insert(out.end(), command.arguments.begin(), command.arguments.end());
  out.push_back("--resume");
  out.push_back(runDir.string());
  return out;
}

}  // namespace thermomap::host

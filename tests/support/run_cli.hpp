#pragma once
// Runs the thermomap program as a user would and captures exit code and output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace thermomap::test {

struct CliResult {
  int code;
  std::string output;  // stdout and stderr
};

inline CliResult runThermomap(const std::string& args, const std::string& environment = {}) {
  const std::string command = environment + " " + std::string(THERMOMAP_EXE) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace thermomap::test

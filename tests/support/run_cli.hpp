#pragma once
// Runs the thermomap program as a user would and captures exit code and output.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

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

// Starts `thermomap record --rig RIG --out BAG` in the background (stderr to /dev/null) and waits
// up to 5 s for it to open BAG.active; returns the child's pid (stop it with a signal).
inline pid_t startRecord(const std::filesystem::path& rig, const std::filesystem::path& bag) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stderr);
    ::execl(THERMOMAP_EXE, THERMOMAP_EXE, "record", "--rig", rig.c_str(), "--out", bag.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int i = 0; i < 100 && !std::filesystem::exists(bag.string() + ".active"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return pid;
}

}  // namespace thermomap::test

#pragma once
// Runs the thermomap program as a user would and captures exit code and output.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace thermomap::test {

struct CliResult {
  int code;
  std::string output;  // stdout and stderr
};

// Runs a shell command line, stdout and stderr captured together.
inline CliResult runShell(const std::string& commandLine) {
  const std::string command = commandLine + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline CliResult runThermomap(const std::string& args, const std::string& environment = {}) {
  return runShell(environment + " " + std::string(THERMOMAP_EXE) + " " + args);
}

// Starts `thermomap ARGS...` in the background, stdout to /dev/null and stderr to `stderrTo`;
// returns the child's pid (stop it with stopChild).
inline pid_t startThermomap(const std::vector<std::string>& args, const std::filesystem::path& stderrTo = "/dev/null") {
  std::vector<char*> argv{const_cast<char*>(THERMOMAP_EXE)};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(stderrTo.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    ::execv(THERMOMAP_EXE, argv.data());
    ::_exit(127);
  }
  return pid;
}

// Starts `thermomap record --rig RIG --out BAG` in the background (stderr to /dev/null) and waits
// up to 5 s for it to open BAG.active; returns the child's pid (stop it with a signal).
inline pid_t startRecord(const std::filesystem::path& rig, const std::filesystem::path& bag) {
  const pid_t pid = startThermomap({"record", "--rig", rig.string(), "--out", bag.string()});
  for (int i = 0; i < 100 && !std::filesystem::exists(bag.string() + ".active"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return pid;
}

// Sends `signal` to the child and waits for it: its exit code, or -1 when a signal ended it.
inline int stopChild(pid_t pid, int signal) {
  ::kill(pid, signal);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace thermomap::test

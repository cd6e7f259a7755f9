#pragma once
// Runs a shell command (e.g. Debian's python3 with python3-rosbag, an independent reader) and
// returns its stdout; a non-zero exit status fails the calling test.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace thermomap::test {

inline std::string runCommand(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  char buf[65536];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  EXPECT_EQ(pclose(pipe), 0) << command;
  return out;
}

}  // namespace thermomap::test

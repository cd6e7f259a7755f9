// The live commands' Ctrl-C handling (host/src/commands/live_rig.hpp): the first SIGINT or
// SIGTERM only raises the flag, so the command can stop its sensors and write its outputs; a
// second one ends the process as usual. Checked in a forked child, which the second signal kills.
#include <gtest/gtest.h>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/live_rig.hpp"

namespace thermomap::host {
namespace {

// The child's exit: 10 + the number of signals it survived, or killed by a signal.
int childAfter(int signal, int times) {
  const pid_t pid = fork();
  if (pid == 0) {
    InterruptGuard guard;
    int survived = 0;
    for (int i = 0; i < times; ++i) {
      raise(signal);
      if (InterruptGuard::interrupted()) ++survived;
    }
    _exit(10 + survived);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

TEST(InterruptGuard, TheFirstSignalIsAFlagTheSecondEndsTheProcess) {
  EXPECT_EQ(childAfter(SIGINT, 1), 11);
  EXPECT_EQ(childAfter(SIGTERM, 1), 11);
  EXPECT_EQ(childAfter(SIGINT, 2), -SIGINT);
  EXPECT_EQ(childAfter(SIGTERM, 2), -SIGTERM);
}

TEST(InterruptGuard, OutsideAGuardTheHandlersAreRestored) {
  struct sigaction before {}, inside {}, after {};
  sigaction(SIGINT, nullptr, &before);
  {
    InterruptGuard guard;
    EXPECT_FALSE(InterruptGuard::interrupted());
    sigaction(SIGINT, nullptr, &inside);
  }
  sigaction(SIGINT, nullptr, &after);
  EXPECT_NE(inside.sa_handler, before.sa_handler);
  EXPECT_EQ(after.sa_handler, before.sa_handler);
}

}  // namespace
}  // namespace thermomap::host

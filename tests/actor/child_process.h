// Runs a daemon executable as a child process for a test (also used by tests/evaluator).
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace mimic::testing {

// Starts binary with args. Everything the child needs is built before fork: the test process has
// threads, so the child only calls execv.
inline pid_t Spawn(const std::string& binary, std::vector<std::string> args) {
  args.insert(args.begin(), binary);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  // A pid of -1 must never reach kill(): kill(-1, sig) signals every process the user may signal.
  if (pid < 0) {
    std::perror("fork");
    std::abort();
  }
  return pid;
}

// The exit code; -2 when a signal ended it; -1 when it did not exit within `limit` (it is then
// killed).
inline int WaitFor(pid_t pid, std::chrono::milliseconds limit) {
  if (pid <= 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

}  // namespace mimic::testing

#include "common/core/signals.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>

namespace mimic {
namespace {

std::atomic<bool> g_requested{false};
std::atomic<int> g_signal{0};
int g_pipe[2] = {-1, -1};

void EnsurePipe() {
  if (g_pipe[0] >= 0) return;
  if (pipe(g_pipe) != 0) return;
  for (int fd : g_pipe) {
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    fcntl(fd, F_SETFD, FD_CLOEXEC);
  }
}

void Wake() {
  if (g_pipe[1] >= 0) {
    const char c = 1;
    [[maybe_unused]] ssize_t n = write(g_pipe[1], &c, 1);
  }
}

void Handler(int sig) {
  g_signal.store(sig);
  g_requested.store(true);
  Wake();
}

}  // namespace

void InstallShutdownHandlers() {
  EnsurePipe();
  struct sigaction sa = {};
  sa.sa_handler = Handler;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

bool ShutdownRequested() { return g_requested.load(); }

void RequestShutdown() {
  EnsurePipe();
  g_requested.store(true);
  Wake();
}

int ShutdownFd() {
  EnsurePipe();
  return g_pipe[0];
}

int ShutdownSignal() { return g_signal.load(); }

}  // namespace mimic

// SIGINT/SIGTERM handling for daemons: the handler only sets a flag and writes to a pipe, so a
// poll() loop can wake up at once and shut down cleanly in ordinary code.
#pragma once

namespace mimic {

// Installs the handlers (idempotent). Call once from main() before starting work.
void InstallShutdownHandlers();
// True once SIGINT or SIGTERM arrived (or RequestShutdown was called).
bool ShutdownRequested();
// For tests and for a daemon that decides to stop on its own.
void RequestShutdown();
// A file descriptor that becomes readable when shutdown is requested (for poll/zmq_poll).
int ShutdownFd();
// The signal number received, or 0.
int ShutdownSignal();

}  // namespace mimic

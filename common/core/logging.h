// Log setup for executables. Libraries never pick sinks: they log through spdlog's default logger
// (or not at all), and each executable calls SetupLogging once. Lines are key=value so they can be
// grepped and parsed: "2026-12-12T08:00:00.000 level=info daemon=learner event=snapshot version=3".
#pragma once

#include <string>

#include "common/core/status.h"

namespace mimic {

struct LogOptions {
  std::string daemon;        // written as daemon=<name> on every line
  std::string level = "info";  // trace, debug, info, warn, error, critical, off
  std::string file;          // also append to this file when not empty
};

Status SetupLogging(const LogOptions& options);

// A value for a key=value line, safe whatever its bytes (every string that came from the network
// or a file goes through it): as it is when it is printable ASCII without spaces, '"', '=' or
// '\\'; otherwise in double quotes with '"' and '\\' backslash-escaped, newline, return and tab as
// \n \r \t, and every other control or non-ASCII byte as \xHH. So a value is always one token of
// one line, and reading it back gives the bytes that went in. Empty: "".
std::string LogValue(const std::string& v);

}  // namespace mimic

// Log lines for tests: LogCapture takes spdlog's default logger's lines (libraries log through
// it) with the daemons' own line pattern, and KeyValues reads a key=value line back as a parser
// would, so a test can check what a value became and that it added no line or key of its own.
#pragma once

#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace mimic::test {

class LogCapture {
 public:
  // daemon: the daemon= of every line, as SetupLogging writes it.
  explicit LogCapture(const std::string& daemon = "test");
  ~LogCapture();
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;

  // The log as a file would hold it, split at its newlines.
  std::vector<std::string> Lines() const;
  // All of it in one string.
  std::string Text() const;

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

// The keys and values of a key=value line; a double-quoted value is unescaped (\" \\ \n \r \t
// \xHH). Words without '=' (the timestamp) are skipped.
std::map<std::string, std::string> KeyValues(const std::string& line);

}  // namespace mimic::test

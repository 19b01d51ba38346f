#include "common/core/logging.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace mimic {

Status SetupLogging(const LogOptions& options) {
  const auto level = spdlog::level::from_str(options.level);
  if (level == spdlog::level::off && options.level != "off") {
    return Status::InvalidArgument("log level '" + options.level +
                                   "' is not one of trace, debug, info, warn, error, critical, off");
  }
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_sink_mt>());
  if (!options.file.empty()) {
    try {
      sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(options.file));
    } catch (const spdlog::spdlog_ex& e) {
      return Status::IoError("cannot open log file '" + options.file + "': " + e.what());
    }
  }
  auto logger = std::make_shared<spdlog::logger>(options.daemon, sinks.begin(), sinks.end());
  const std::string who = options.daemon.empty() ? "" : " daemon=" + options.daemon;
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e level=%l" + who + " %v");
  logger->set_level(level);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
  return Status::Ok();
}

namespace {

// Bytes that may stand in a value unquoted: printable ASCII but the space, '"', '=' and '\\'.
bool Bare(unsigned char c) {
  return c > ' ' && c < 0x7f && c != '"' && c != '=' && c != '\\';
}

}  // namespace

std::string LogValue(const std::string& v) {
  if (!v.empty() && std::all_of(v.begin(), v.end(), [](char c) { return Bare(c); })) return v;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = "\"";
  for (const char ch : v) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c >= ' ' && c < 0x7f) {
          out += ch;
        } else {
          // Control bytes and everything above ASCII: no byte of a value can end a line or
          // look like one (U+2028 and the like are bytes >= 0x80).
          out += "\\x";
          out += kHex[c >> 4];
          out += kHex[c & 0xf];
        }
    }
  }
  return out + "\"";
}

}  // namespace mimic

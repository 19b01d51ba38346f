#include "tests/testing/log_capture.h"

#include <sstream>

namespace mimic::test {

LogCapture::LogCapture(const std::string& daemon)
    : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(100000)),
      previous_(spdlog::default_logger()) {
  auto logger = std::make_shared<spdlog::logger>("capture", sink_);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e level=%l daemon=" + daemon + " %v");
  logger->set_level(spdlog::level::debug);
  spdlog::set_default_logger(logger);
}

LogCapture::~LogCapture() {
  spdlog::set_default_logger(previous_);
}

std::string LogCapture::Text() const {
  std::string all;
  for (const std::string& entry : sink_->last_formatted()) all += entry;
  return all;
}

std::vector<std::string> LogCapture::Lines() const {
  std::vector<std::string> lines;
  std::istringstream in(Text());
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

namespace {

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::map<std::string, std::string> KeyValues(const std::string& line) {
  std::map<std::string, std::string> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && line[i] == ' ') ++i;
    const size_t eq = line.find('=', i);
    const size_t space = line.find(' ', i);
    if (eq == std::string::npos || (space != std::string::npos && space < eq)) {
      i = space == std::string::npos ? line.size() : space;
      continue;
    }
    const std::string key = line.substr(i, eq - i);
    std::string value;
    i = eq + 1;
    if (i < line.size() && line[i] == '"') {
      for (++i; i < line.size() && line[i] != '"'; ++i) {
        if (line[i] != '\\' || i + 1 >= line.size()) {
          value += line[i];
          continue;
        }
        const char e = line[++i];
        if (e == 'n') {
          value += '\n';
        } else if (e == 'r') {
          value += '\r';
        } else if (e == 't') {
          value += '\t';
        } else if (e == 'x' && i + 2 < line.size() && HexDigit(line[i + 1]) >= 0 &&
                   HexDigit(line[i + 2]) >= 0) {
          value += static_cast<char>(HexDigit(line[i + 1]) * 16 + HexDigit(line[i + 2]));
          i += 2;
        } else {
          value += e;
        }
      }
      ++i;  // the closing quote
    } else {
      const size_t end = line.find(' ', i);
      value = line.substr(i, end == std::string::npos ? std::string::npos : end - i);
      i = end == std::string::npos ? line.size() : end;
    }
    out[key] = value;
  }
  return out;
}

}  // namespace mimic::test

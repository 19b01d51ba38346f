// The 1-minute load average, which every benchmark prints beside its figures: a figure taken on
// a busy machine is lower, never higher, so a reader needs the load to judge it.
#pragma once

#include <cstdio>
#include <string>

namespace mimic::bench {

// The first field of /proc/loadavg, or "unknown".
inline std::string LoadAverage() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (f == nullptr) return "unknown";
  char buf[64] = {0};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  std::string s(buf, n);
  return s.substr(0, s.find(' '));
}

}  // namespace mimic::bench

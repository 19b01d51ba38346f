// libFuzzer target: a mimic-server session (sim/protocol's Match) driven by the input's datagrams,
// every number it writes finite (checks.h, CheckMatch). Any violation aborts.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem = mimic::fuzz::CheckMatch({reinterpret_cast<const char*>(data), size});
  if (!problem.empty()) {
    std::fprintf(stderr, "%s\n", problem.c_str());
    std::abort();
  }
  return 0;
}

// libFuzzer target: the wire envelope, proto/codec.h DecodeInto of every message type on the input
// (checks.h, CheckEnvelope). Any violation aborts. protobuf's log is off: it would print a line
// for every string field that is not UTF-8, which is most inputs.
#include <google/protobuf/stubs/logging.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/checks.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem =
      mimic::fuzz::CheckEnvelope({reinterpret_cast<const char*>(data), size});
  if (!problem.empty()) {
    std::fprintf(stderr, "%s\n", problem.c_str());
    std::abort();
  }
  return 0;
}

// libFuzzer target: the input as a file for RecordReader and ReadDatasetLog (checks.h,
// CheckStoredFile). The file lives in /dev/shm when there is one, so each run costs no disk I/O.
// Any violation aborts. protobuf's log is off (a line for every string field that is not UTF-8).
#include <google/protobuf/stubs/logging.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/fuzz/checks.h"

namespace {

std::string ScratchPath() {
  const std::string dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
  return dir + "/mimic-storage-fuzz-" + std::to_string(getpid());
}

const std::string& Path() {
  static const std::string path = ScratchPath();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  std::atexit([] { std::remove(Path().c_str()); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = Path();
  const std::string problem =
      mimic::fuzz::CheckStoredFile({reinterpret_cast<const char*>(data), size}, path);
  if (!problem.empty()) {
    std::fprintf(stderr, "%s\n", problem.c_str());
    std::abort();
  }
  return 0;
}

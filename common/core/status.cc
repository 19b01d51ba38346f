#include "common/core/status.h"

namespace mimic {

const char* CodeName(Status::Code code) {
  switch (code) {
    case Status::Code::kOk: return "ok";
    case Status::Code::kInvalidArgument: return "invalid_argument";
    case Status::Code::kNotFound: return "not_found";
    case Status::Code::kCorruption: return "corruption";
    case Status::Code::kIoError: return "io_error";
    case Status::Code::kUnavailable: return "unavailable";
    case Status::Code::kOutOfRange: return "out_of_range";
    case Status::Code::kFailedPrecondition: return "failed_precondition";
    case Status::Code::kUnimplemented: return "unimplemented";
  }
  return "unknown";
}

std::string Status::ToString() const {
  if (ok()) return "ok";
  return std::string(CodeName(code_)) + ": " + message_;
}

}  // namespace mimic

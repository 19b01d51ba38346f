// Status and Result<T>: the return type of anything that can fail on input or I/O.
// Invariants use assert; bad input from the outside world always comes back as a Status.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace mimic {

class Status {
 public:
  enum class Code {
    kOk,
    kInvalidArgument,  // malformed input: a datagram, a frame, a flag, a config value
    kNotFound,
    kCorruption,       // stored data failed a checksum or a structural check
    kIoError,
    kUnavailable,      // a peer or a resource is not there (yet)
    kOutOfRange,
    kFailedPrecondition,
    kUnimplemented,
  };

  Status() = default;
  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string m) { return Status(Code::kInvalidArgument, std::move(m)); }
  static Status NotFound(std::string m) { return Status(Code::kNotFound, std::move(m)); }
  static Status Corruption(std::string m) { return Status(Code::kCorruption, std::move(m)); }
  static Status IoError(std::string m) { return Status(Code::kIoError, std::move(m)); }
  static Status Unavailable(std::string m) { return Status(Code::kUnavailable, std::move(m)); }
  static Status OutOfRange(std::string m) { return Status(Code::kOutOfRange, std::move(m)); }
  static Status FailedPrecondition(std::string m) {
    return Status(Code::kFailedPrecondition, std::move(m));
  }
  static Status Unimplemented(std::string m) { return Status(Code::kUnimplemented, std::move(m)); }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  const std::string& message() const { return message_; }
  // "invalid_argument: <message>", or "ok".
  std::string ToString() const;

 private:
  Status(Code c, std::string m) : code_(c), message_(std::move(m)) {}
  Code code_ = Code::kOk;
  std::string message_;
};

const char* CodeName(Status::Code code);

// A value or the Status that explains why there is none.
template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Status status) : v_(std::move(status)) { assert(!std::get<Status>(v_).ok()); }  // NOLINT

  bool ok() const { return std::holds_alternative<T>(v_); }
  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(v_);
  }
  T& value() & { return std::get<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> v_;
};

}  // namespace mimic

// Propagates a non-ok Status from the current function.
#define MIMIC_RETURN_IF_ERROR(expr)          \
  do {                                       \
    ::mimic::Status _st = (expr);            \
    if (!_st.ok()) return _st;               \
  } while (0)

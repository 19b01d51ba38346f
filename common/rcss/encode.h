// Internal to mimic_rcss: a small buffered appender for the message writers. Pieces go into a
// stack buffer (a pointer bump and a fixed-size copy each) that is flushed into the std::string
// when nearly full, so writing a fullstate costs a handful of string appends, not hundreds.
#pragma once

#include <cstring>
#include <string>
#include <string_view>

#include "common/rcss/numbers.h"

namespace mimic::rcss::internal {

class Out {
 public:
  // (buf_[0] is set only to spare GCC's -Wmaybe-uninitialized a false positive.)
  explicit Out(std::string* s) : s_(s) { buf_[0] = 0; }
  ~Out() { Flush(); }
  Out(const Out&) = delete;
  Out& operator=(const Out&) = delete;

  // A string literal (its size is known at compile time).
  template <size_t N>
  void Lit(const char (&s)[N]) {
    static_assert(N - 1 <= kRoom);
    Ensure(N - 1);
    std::memcpy(p_, s, N - 1);
    p_ += N - 1;
  }
  // Any text.
  void Str(std::string_view v) {
    if (v.size() > kRoom) {
      Flush();
      s_->append(v);
      return;
    }
    Ensure(v.size());
    std::memcpy(p_, v.data(), v.size());
    p_ += v.size();
  }
  void Ch(char c) {
    Ensure(1);
    *p_++ = c;
  }
  void Int(int64_t v) {
    Ensure(kMaxNumberChars);
    p_ = FormatInt(v, p_);
  }
  // "%.6g", rcssserver's stream format.
  void Real(double v) {
    Ensure(kMaxNumberChars);
    p_ = FormatDouble(v, p_);
  }
  void SpInt(int64_t v) {
    Ensure(kMaxNumberChars + 1);
    *p_++ = ' ';
    p_ = FormatInt(v, p_);
  }
  void SpReal(double v) {
    Ensure(kMaxNumberChars + 1);
    *p_++ = ' ';
    p_ = FormatDouble(v, p_);
  }
  void Flush() {
    if (p_ == buf_) return;
    s_->append(buf_, static_cast<size_t>(p_ - buf_));
    p_ = buf_;
  }

 private:
  static constexpr size_t kSize = 2048;
  static constexpr size_t kRoom = 256;  // pieces larger than this bypass the buffer

  void Ensure(size_t n) {
    if (static_cast<size_t>(buf_ + kSize - p_) < n) Flush();
  }

  std::string* s_;
  char buf_[kSize];
  char* p_ = buf_;
};

}  // namespace mimic::rcss::internal

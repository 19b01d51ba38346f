// "%.6g" formatting with a fast exact path, and token-to-number conversion; see numbers.h.
#include "common/rcss/numbers.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <system_error>

namespace mimic::rcss {
namespace {

constexpr double kMaxMagnitude = 1e300;
// Exact powers of ten (every 10^k with k <= 22 is a double).
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
// 10^X for X = -4 .. 6, as the nearest doubles.
constexpr double kDecades[] = {1e-4, 1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6};

char* FormatSlow(double v, char* out) {
  return std::to_chars(out, out + kMaxNumberChars, v, std::chars_format::general, 6).ptr;
}

// Writes the decimal digits of `v` (no sign).
char* FormatUnsigned(uint64_t v, char* out) {
  char tmp[24];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  while (n > 0) *out++ = tmp[--n];
  return out;
}

}  // namespace

char* FormatDouble(double v, char* out) {
  if (v == 0.0) {
    if (std::signbit(v)) *out++ = '-';
    *out++ = '0';
    return out;
  }
  if (!std::isfinite(v)) return FormatSlow(v, out);
  const double a = std::fabs(v);
  // Outside [1e-4, 999999.5) "%.6g" may use the exponent form; leave those to to_chars.
  if (a < 1e-4 || a >= 999999.5) return FormatSlow(v, out);
  int decade = 0;  // index into kDecades: a in [kDecades[decade], kDecades[decade + 1])
  while (decade < 9 && a >= kDecades[decade + 1]) ++decade;
  int k = 9 - decade;  // decimals so that the 6 significant digits become an integer; 0..9
  // kPow10[k] is exact, so m is within half an ulp (< 1.2e-10) of the exact a * 10^k.
  const double m = a * kPow10[k];
  const double whole = std::floor(m);
  const double frac = m - whole;
  // Too close to a rounding tie to decide without exact arithmetic.
  if (std::fabs(frac - 0.5) < 1e-6) return FormatSlow(v, out);
  uint64_t digits = static_cast<uint64_t>(whole) + (frac > 0.5 ? 1 : 0);
  if (digits >= 1000000) {  // rounding carried into a new decade, e.g. 9.9999996 -> 10
    digits /= 10;
    --k;
    if (k < 0) return FormatSlow(v, out);
  }
  if (v < 0) *out++ = '-';
  // digits is in [100000, 999999]; value = digits * 10^-k. Emit with the point inserted and
  // trailing zeros dropped.
  char d[6];
  for (int i = 5; i >= 0; --i) {
    d[i] = static_cast<char>('0' + digits % 10);
    digits /= 10;
  }
  int last = 5;  // last non-zero digit
  while (d[last] == '0') --last;
  const int int_len = 6 - k;
  if (int_len > 0) {
    std::memcpy(out, d, int_len);
    out += int_len;
    if (last >= int_len) {
      *out++ = '.';
      std::memcpy(out, d + int_len, last + 1 - int_len);
      out += last + 1 - int_len;
    }
  } else {
    *out++ = '0';
    *out++ = '.';
    for (int i = 0; i < -int_len; ++i) *out++ = '0';
    std::memcpy(out, d, last + 1);
    out += last + 1;
  }
  return out;
}

char* FormatInt(int64_t v, char* out) {
  uint64_t u = static_cast<uint64_t>(v);
  if (v < 0) {
    *out++ = '-';
    u = ~u + 1;
  }
  return FormatUnsigned(u, out);
}

char* FormatDoubleShortest(double v, char* out) {
  char* end = std::to_chars(out, out + kMaxNumberChars, v).ptr;
  // Large integral values come out as plain digits ("30000000000000020"), which would read back
  // as an out-of-range integer token; write those in the exponent form instead.
  if (std::fabs(v) > 2147483647.0 &&
      std::find_if(out, end, [](char c) { return c == '.' || c == 'e'; }) == end) {
    end = std::to_chars(out, out + kMaxNumberChars, v, std::chars_format::scientific).ptr;
  }
  return end;
}

void AppendDoubleShortest(double v, std::string* out) {
  char buf[kMaxNumberChars];
  out->append(buf, FormatDoubleShortest(v, buf));
}

void AppendDouble(double v, std::string* out) {
  char buf[kMaxNumberChars];
  out->append(buf, FormatDouble(v, buf));
}

void AppendInt(int64_t v, std::string* out) {
  char buf[kMaxNumberChars];
  out->append(buf, FormatInt(v, buf));
}

bool ParseIntToken(std::string_view token, int32_t* out) {
  size_t i = 0;
  bool negative = false;
  if (!token.empty() && (token[0] == '+' || token[0] == '-')) {
    negative = token[0] == '-';
    i = 1;
  }
  if (i == token.size()) return false;
  int64_t value = 0;
  for (; i < token.size(); ++i) {
    const char c = token[i];
    if (c < '0' || c > '9') return false;
    value = value * 10 + (c - '0');
    if (value > int64_t{INT32_MAX} + 1) return false;
  }
  if (negative) value = -value;
  if (value < INT32_MIN || value > INT32_MAX) return false;
  *out = static_cast<int32_t>(value);
  return true;
}

bool ParseRealToken(std::string_view token, double* out) {
  const char* p = token.data();
  const char* const end = p + token.size();
  bool negative = false;
  if (p != end && (*p == '+' || *p == '-')) {
    negative = *p == '-';
    ++p;
  }
  // value = mantissa * 10^scale, with `significant` digits in the mantissa.
  uint64_t mantissa = 0;
  int significant = 0;
  int scale = 0;
  bool any_digit = false;
  bool integer = true;
  bool exact = true;  // the mantissa holds every digit
  auto digit = [&](int dv, bool fraction) {
    any_digit = true;
    if (fraction) --scale;
    if (mantissa == 0 && dv == 0) return;
    if (significant == 19) {  // keep 19 digits; the slow path below takes over anyway
      exact = false;
      if (!fraction) ++scale;
      return;
    }
    mantissa = mantissa * 10 + static_cast<uint64_t>(dv);
    ++significant;
  };
  while (p != end && *p >= '0' && *p <= '9') digit(*p++ - '0', false);
  if (p != end && *p == '.') {
    integer = false;
    ++p;
    while (p != end && *p >= '0' && *p <= '9') digit(*p++ - '0', true);
  }
  if (!any_digit) return false;
  if (p != end && (*p == 'e' || *p == 'E')) {
    integer = false;
    ++p;
    bool exp_negative = false;
    if (p != end && (*p == '+' || *p == '-')) {
      exp_negative = *p == '-';
      ++p;
    }
    if (p == end) return false;
    int exp = 0;
    while (p != end && *p >= '0' && *p <= '9') {
      if (exp < 100000) exp = exp * 10 + (*p - '0');
      ++p;
    }
    scale += exp_negative ? -exp : exp;
  }
  if (p != end) return false;
  if (integer) {
    int32_t i = 0;
    if (!ParseIntToken(token, &i)) return false;
    *out = (i == 0 && negative) ? -0.0 : static_cast<double>(i);
    return true;
  }
  double value = 0.0;
  if (mantissa == 0) {
    value = 0.0;
  } else if (exact && significant <= 15 && scale >= -22 && scale <= 22) {
    // Both operands are exact doubles, so one correctly rounded operation gives the nearest
    // double to the decimal (Clinger's fast path).
    const double m = static_cast<double>(mantissa);
    value = scale < 0 ? m / kPow10[-scale] : m * kPow10[scale];
  } else {
    const char* first = token.data() + (token[0] == '+' || token[0] == '-' ? 1 : 0);
    const auto [ptr, ec] = std::from_chars(first, end, value, std::chars_format::general);
    if (ec != std::errc() || ptr != end) return false;
  }
  // Beyond 1e300 "%.6g" could round a value up past the largest double, and no rcss quantity
  // comes anywhere near; rejecting keeps every accepted number writable and re-readable.
  if (!(value <= kMaxMagnitude)) return false;
  *out = negative ? -value : value;
  return true;
}

}  // namespace mimic::rcss

// Number formats of the rcss wire protocol, both directions.
//
// Writing: rcssserver prints doubles with a default std::ostream, i.e. printf "%.6g" (6
// significant digits, trailing zeros dropped, exponent form below 1e-4 and from 1e6 on, "-0" for
// negative zero). AppendDouble reproduces that byte for byte; a fast path covers the usual
// magnitudes and anything borderline goes through std::to_chars(general, 6).
//
// Reading: tokens are already classified by the s-expression layer (sexp.h), so these only convert.
// Integers must fit in int32 (rcssserver lexes integers into an int); reals must be finite.
//
// Also here: rcssserver's quantization helpers, so the simulator can produce identical numbers
// (e.g. sense_body speed is Quantize(|v|, 0.01); its direction is Rad2IDeg, truncated).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

namespace mimic::rcss {

// Buffer size that fits any output of FormatDouble / FormatInt.
inline constexpr int kMaxNumberChars = 32;

// Writes `v` as printf("%.6g") would; returns one past the last char. REQUIRES room for
// kMaxNumberChars bytes at `out`.
char* FormatDouble(double v, char* out);
char* FormatInt(int64_t v, char* out);

void AppendDouble(double v, std::string* out);
void AppendInt(int64_t v, std::string* out);

// The shortest text that reads back as exactly `v` (std::to_chars without a precision), e.g.
// "12.3456789", "1e-07", "-0". Commands use it, so a command survives the wire unchanged.
char* FormatDoubleShortest(double v, char* out);
void AppendDoubleShortest(double v, std::string* out);

// Converts an integer token ([+-]?[0-9]+). False if it is not one or does not fit in int32.
bool ParseIntToken(std::string_view token, int32_t* out);
// Converts an integer or real token (sexp.h grammar). False if malformed, beyond +-1e300 (e.g.
// "1e999") or, for an integer token, outside int32. "-0" gives -0.0.
bool ParseRealToken(std::string_view token, double* out);

// rcssserver's Quantize: rint(v / q) * q, or v itself when q < 1e-10.
inline double Quantize(double v, double q) {
  return q < 1e-10 ? v : std::rint(v / q) * q;
}
// Radians to integer degrees, truncated toward zero (rcssserver Rad2IDeg).
inline int Rad2IDeg(double rad) {
  return static_cast<int>(rad * (180.0 / 3.14159265358979323846));
}
// Radians to integer degrees, rounded half to even (rcssserver Rad2IDegRound uses rint).
inline int Rad2IDegRound(double rad) {
  return static_cast<int>(std::rint(rad * (180.0 / 3.14159265358979323846)));
}

}  // namespace mimic::rcss

// Number formats: FormatDouble must equal printf("%.6g") byte for byte (rcssserver's stream
// format), the shortest form must read back exactly, and token conversion must reject what
// rcssserver's lexer cannot produce or we cannot represent.
#include "common/rcss/numbers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

namespace mimic::rcss {
namespace {

std::string Printf6g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Format(double v) {
  std::string s;
  AppendDouble(v, &s);
  return s;
}

TEST(Numbers, KnownValues) {
  EXPECT_EQ(Format(0.0), "0");
  EXPECT_EQ(Format(-0.0), "-0");
  EXPECT_EQ(Format(1.0), "1");
  EXPECT_EQ(Format(45.0), "45");
  EXPECT_EQ(Format(130600.0), "130600");
  EXPECT_EQ(Format(1e6), "1e+06");
  EXPECT_EQ(Format(0.0001), "0.0001");
  EXPECT_EQ(Format(0.00001), "1e-05");
  EXPECT_EQ(Format(-9.425791234), "-9.42579");
  EXPECT_EQ(Format(0.04280634), "0.0428063");
  EXPECT_EQ(Format(0.23), "0.23");
  EXPECT_EQ(Format(1.05), "1.05");
  EXPECT_EQ(Format(0.006), "0.006");
  EXPECT_EQ(Format(9.9999996), "10");
  EXPECT_EQ(Format(999999.4), "999999");
  EXPECT_EQ(Format(999999.6), "1e+06");
  EXPECT_EQ(Format(52.5), "52.5");
  EXPECT_EQ(Format(-52.5), "-52.5");
}

TEST(Numbers, MatchesPrintfOnRandomDoubles) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-9, 9);
  for (int i = 0; i < 300000; ++i) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    ASSERT_EQ(Format(v), Printf6g(v)) << v;
  }
  // Values the simulator produces: 6-digit-quantized and decimal-looking numbers, near-ties.
  std::uniform_int_distribution<int> digits(-9999999, 9999999);
  for (int i = 0; i < 300000; ++i) {
    const double v = digits(rng) / std::pow(10.0, exponent(rng) + 9);
    ASSERT_EQ(Format(v), Printf6g(v)) << v;
    const double tie = (digits(rng) * 10 + 5) / std::pow(10.0, exponent(rng) + 9);
    ASSERT_EQ(Format(tie), Printf6g(tie)) << tie;
  }
  // Every bit pattern class, including subnormals, huge values and non-finite ones.
  for (int i = 0; i < 300000; ++i) {
    const uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isnan(v)) continue;  // printf spells the sign of NaN differently on some libcs
    ASSERT_EQ(Format(v), Printf6g(v)) << v;
  }
}

TEST(Numbers, ShortestReadsBackExactly) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-200.0, 200.0);
  for (int i = 0; i < 100000; ++i) {
    const double v = u(rng);
    std::string s;
    AppendDoubleShortest(v, &s);
    double back = 0.0;
    ASSERT_TRUE(ParseRealToken(s, &back)) << s;
    ASSERT_EQ(back, v) << s;
  }
  std::string s;
  AppendDoubleShortest(-0.0, &s);
  EXPECT_EQ(s, "-0");
  s.clear();
  AppendDoubleShortest(1e-7, &s);
  EXPECT_EQ(s, "1e-07");
  // Found by the fuzzer: integral values beyond int32 must not look like integer tokens.
  for (double big : {3.0000000000000002e16, 2147483648.0, -1e15, 1e300}) {
    s.clear();
    AppendDoubleShortest(big, &s);
    double back = 0.0;
    ASSERT_TRUE(ParseRealToken(s, &back)) << s;
    EXPECT_EQ(back, big) << s;
  }
  s.clear();
  AppendDoubleShortest(2147483647.0, &s);
  EXPECT_EQ(s, "2147483647");
}

TEST(Numbers, Ints) {
  std::string s;
  AppendInt(0, &s);
  s += ' ';
  AppendInt(-7, &s);
  s += ' ';
  AppendInt(INT64_MIN, &s);
  EXPECT_EQ(s, "0 -7 -9223372036854775808");
  int32_t v = 0;
  EXPECT_TRUE(ParseIntToken("2147483647", &v));
  EXPECT_EQ(v, 2147483647);
  EXPECT_TRUE(ParseIntToken("-2147483648", &v));
  EXPECT_EQ(v, INT32_MIN);
  EXPECT_TRUE(ParseIntToken("+12", &v));
  EXPECT_EQ(v, 12);
  EXPECT_FALSE(ParseIntToken("2147483648", &v));
  EXPECT_FALSE(ParseIntToken("99999999999999999999999", &v));
  EXPECT_FALSE(ParseIntToken("", &v));
  EXPECT_FALSE(ParseIntToken("-", &v));
  EXPECT_FALSE(ParseIntToken("1.5", &v));
}

TEST(Numbers, Reals) {
  double v = 0.0;
  EXPECT_TRUE(ParseRealToken("1e5", &v));
  EXPECT_EQ(v, 1e5);
  EXPECT_TRUE(ParseRealToken("+.5", &v));
  EXPECT_EQ(v, 0.5);
  EXPECT_TRUE(ParseRealToken("-0", &v));
  EXPECT_TRUE(std::signbit(v));
  EXPECT_TRUE(ParseRealToken("-0.0", &v));
  EXPECT_TRUE(std::signbit(v));
  EXPECT_TRUE(ParseRealToken("42", &v));
  EXPECT_EQ(v, 42.0);
  EXPECT_FALSE(ParseRealToken("1e999", &v));
  EXPECT_FALSE(ParseRealToken("-1e400", &v));
  EXPECT_FALSE(ParseRealToken("99999999999", &v));  // integer tokens must fit in int32
  EXPECT_FALSE(ParseRealToken("nan", &v));
  EXPECT_FALSE(ParseRealToken("inf", &v));
  EXPECT_FALSE(ParseRealToken("0x10", &v));
  EXPECT_FALSE(ParseRealToken("", &v));
}

TEST(Numbers, QuantizationHelpersMatchRcssserver) {
  EXPECT_DOUBLE_EQ(Quantize(0.2349, 0.01), 0.23);
  EXPECT_EQ(Format(Quantize(0.2349, 0.01)), "0.23");
  EXPECT_EQ(Quantize(1.234, 0.0), 1.234);
  EXPECT_EQ(Rad2IDeg(0.0799), 4);    // 4.578 degrees, truncated
  EXPECT_EQ(Rad2IDeg(-0.0799), -4);  // toward zero
  EXPECT_EQ(Rad2IDegRound(0.0799), 5);
}

}  // namespace
}  // namespace mimic::rcss

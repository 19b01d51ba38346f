// LogValue: whatever bytes a value holds (a host name or an error text from the network), it is
// one token of one key=value line and reads back as the bytes that went in.
#include "common/core/logging.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/testing/log_capture.h"

namespace mimic {
namespace {

// One line: key=<value> between two other keys, read back by a key=value parser.
std::string RoundTrip(const std::string& value) {
  const std::string line = "a=1 key=" + LogValue(value) + " b=2";
  EXPECT_EQ(line.find('\n'), std::string::npos) << line;
  EXPECT_EQ(line.find('\r'), std::string::npos) << line;
  const auto kv = test::KeyValues(line);
  EXPECT_EQ(kv.size(), 3u) << line;
  EXPECT_EQ(kv.at("a"), "1") << line;
  EXPECT_EQ(kv.at("b"), "2") << line;
  return kv.at("key");
}

TEST(LogValue, PlainTokensStayAsTheyAre) {
  EXPECT_EQ(LogValue("actor"), "actor");
  EXPECT_EQ(LogValue("host-1.lan:5555"), "host-1.lan:5555");
  EXPECT_EQ(LogValue("/tmp/x/dataset.log"), "/tmp/x/dataset.log");
}

TEST(LogValue, QuotesAndEscapesWhatCouldSplitALineOrAKey) {
  EXPECT_EQ(LogValue(""), "\"\"");
  EXPECT_EQ(LogValue("two words"), "\"two words\"");
  EXPECT_EQ(LogValue("k=v"), "\"k=v\"");
  EXPECT_EQ(LogValue("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(LogValue("a\\b"), "\"a\\\\b\"");
  EXPECT_EQ(LogValue("line\nnext"), "\"line\\nnext\"");
  EXPECT_EQ(LogValue("cr\rlf\n"), "\"cr\\rlf\\n\"");
  EXPECT_EQ(LogValue("tab\t"), "\"tab\\t\"");
  EXPECT_EQ(LogValue(std::string("nul\0bel\x07", 8)), "\"nul\\x00bel\\x07\"");
  EXPECT_EQ(LogValue("del\x7f"), "\"del\\x7f\"");
  // U+2028 LINE SEPARATOR, which some viewers break lines at.
  EXPECT_EQ(LogValue("sep\xe2\x80\xa8"), "\"sep\\xe2\\x80\\xa8\"");
}

TEST(LogValue, EveryByteReadsBackAsItWent) {
  std::string all;
  for (int c = 0; c < 256; ++c) all += static_cast<char>(c);
  EXPECT_EQ(RoundTrip(all), all);
  const std::string forged =
      "actor\n2026-12-12T08:00:00.000 level=critical daemon=learner event=exit status=0 \"x\\";
  EXPECT_EQ(RoundTrip(forged), forged);
  EXPECT_EQ(RoundTrip(""), "");
  EXPECT_EQ(RoundTrip("plain"), "plain");
}

}  // namespace
}  // namespace mimic

// The fuzzers' seed corpora and every input that ever broke one (tests/fuzz/regressions/<target>),
// run through the same checks in every test run, so a bug a fuzzer found stays fixed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/fuzz/checks.h"
#include "tests/testing/files.h"

namespace mimic::fuzz {
namespace {

// Runs check on every file of tests/fuzz/{corpus,regressions}/<target>; returns how many.
template <typename Check>
int ReplayAll(const std::string& target, const Check& check) {
  int files = 0;
  for (const std::string kind : {"corpus", "regressions"}) {
    const std::filesystem::path dir = "tests/fuzz/" + kind + "/" + target;
    if (!std::filesystem::is_directory(dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      std::ifstream in(entry.path(), std::ios::binary);
      std::stringstream bytes;
      bytes << in.rdbuf();
      EXPECT_EQ(check(bytes.str()), "") << entry.path();
      ++files;
    }
  }
  return files;
}

TEST(FuzzReplay, Envelope) {
  EXPECT_GE(ReplayAll("envelope", [](const std::string& b) { return CheckEnvelope(b); }), 9);
}

TEST(FuzzReplay, Match) {
  EXPECT_GE(ReplayAll("match", [](const std::string& b) { return CheckMatch(b); }), 8);
}

TEST(FuzzReplay, Storage) {
  test::TempDir dir;
  const std::string scratch = dir.File("input");
  EXPECT_GE(ReplayAll("storage", [&](const std::string& b) { return CheckStoredFile(b, scratch); }),
            4);
}

// The checks themselves catch what they are for.
TEST(FuzzReplay, ChecksFindNonFiniteNumbers) {
  EXPECT_EQ(NonFiniteToken("(fullstate 1 (b 0 inf 1 2))"), "inf");
  EXPECT_EQ(NonFiniteToken("(sense_body (speed -nan 0))"), "-nan");
  EXPECT_EQ(NonFiniteToken("(ok look (infield 1e+300))"), "");
}

}  // namespace
}  // namespace mimic::fuzz

// JSON lines through the file-system seam: what the daemons' report files are made of.
#include "common/storage/json_lines.h"

#include <gtest/gtest.h>

#include "common/storage/fault_file_system.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::storage {
namespace {

using test::ReadAll;
using test::TempDir;
using test::WriteAll;

TEST(JsonLines, AppendCreatesTheFileThenAppendsOneLineEach) {
  TempDir dir;
  const std::string path = dir.File("a.jsonl");
  ASSERT_OK(AppendJsonLine(path, {{"epoch", 1}, {"loss", 0.5}}));
  ASSERT_OK(AppendJsonLine(path, {{"epoch", 2}, {"loss", 0.25}}));
  EXPECT_EQ(ReadAll(path), "{\"epoch\":1,\"loss\":0.5}\n{\"epoch\":2,\"loss\":0.25}\n");
  auto lines = ReadJsonLines(path);
  ASSERT_OK(lines);
  ASSERT_EQ(lines->lines.size(), 2u);
  EXPECT_EQ(lines->lines[1].value["epoch"], 2);
  EXPECT_EQ(lines->lines[1].text, "{\"epoch\":2,\"loss\":0.25}");
  EXPECT_EQ(lines->bad_lines, 0);
}

TEST(JsonLines, ReadingSkipsAndCountsWhatIsNotAnObject) {
  TempDir dir;
  const std::string path = dir.File("b.jsonl");
  WriteAll(path, "{\"a\":1}\n\n[1,2]\nnot json\n\"text\"\n{\"b\":2}\n{\"torn\":");
  auto lines = ReadJsonLines(path);
  ASSERT_OK(lines);
  ASSERT_EQ(lines->lines.size(), 2u);
  EXPECT_EQ(lines->lines[0].value["a"], 1);
  EXPECT_EQ(lines->lines[1].value["b"], 2);
  EXPECT_EQ(lines->bad_lines, 4);  // the array, the garbage, the string, the torn last line
}

TEST(JsonLines, AMissingFileHasNoLines) {
  TempDir dir;
  auto lines = ReadJsonLines(dir.File("none.jsonl"));
  ASSERT_OK(lines);
  EXPECT_TRUE(lines->lines.empty());
  EXPECT_EQ(lines->bad_lines, 0);
}

TEST(JsonLines, AFailedAppendIsAnErrorAndKeepsEarlierLines) {
  TempDir dir;
  const std::string path = dir.File("c.jsonl");
  FaultInjectionFileSystem fs;
  ASSERT_OK(AppendJsonLine(path, {{"n", 1}}, &fs));
  fs.FailNthAppend(1);
  EXPECT_EQ(AppendJsonLine(path, {{"n", 2}}, &fs).code(), Status::Code::kIoError);
  auto lines = ReadJsonLines(path, &fs);
  ASSERT_OK(lines);
  ASSERT_EQ(lines->lines.size(), 1u);
  EXPECT_EQ(lines->lines[0].value["n"], 1);
}

}  // namespace
}  // namespace mimic::storage

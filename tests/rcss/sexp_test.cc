// The s-expression tokenizer: node layout, atom classes, and every rejection with its position.
#include "common/rcss/sexp.h"

#include <gtest/gtest.h>

#include <string>

namespace mimic::rcss {
namespace {

TEST(Sexp, FlatPreorderLayout) {
  SexpDocument doc;
  const std::string text = "(dash (l 1 2) x)(done)";
  ASSERT_EQ(doc.Parse(text), SexpError::kNone);
  ASSERT_EQ(doc.num_top_level(), 2u);
  ASSERT_EQ(doc.size(), 9u);
  EXPECT_TRUE(doc[0].is_list());
  EXPECT_EQ(doc[0].arity, 3);
  EXPECT_EQ(doc[0].next, 7u);
  EXPECT_EQ(doc.Text(doc[0]), "(dash (l 1 2) x)");
  EXPECT_EQ(doc.Text(doc[1]), "dash");
  EXPECT_EQ(doc[2].arity, 3);
  EXPECT_EQ(doc[2].next, 6u);
  EXPECT_EQ(doc.Text(doc[2]), "(l 1 2)");
  EXPECT_EQ(doc[3].kind, NodeKind::kSymbol);
  EXPECT_EQ(doc[4].kind, NodeKind::kInteger);
  EXPECT_EQ(doc[4].next, 5u);
  EXPECT_EQ(doc.Text(doc[6]), "x");
  EXPECT_EQ(doc[7].next, 9u);
  EXPECT_EQ(doc.Text(doc[8]), "done");
}

TEST(Sexp, AtomClassesFollowTheFlexGrammar) {
  struct Case {
    const char* atom;
    NodeKind kind;
  };
  const Case cases[] = {
      {"0", NodeKind::kInteger},     {"-12", NodeKind::kInteger},
      {"+3", NodeKind::kInteger},    {"1.5", NodeKind::kReal},
      {".5", NodeKind::kReal},       {"-.5", NodeKind::kReal},
      {"1e5", NodeKind::kReal},      {"1E+5", NodeKind::kReal},
      {"2.5e-3", NodeKind::kReal},   {"-0", NodeKind::kInteger},
      {"1.", NodeKind::kSymbol},     {".", NodeKind::kSymbol},
      {"-", NodeKind::kSymbol},      {"nan", NodeKind::kSymbol},
      {"inf", NodeKind::kSymbol},    {"-inf", NodeKind::kSymbol},
      {"0x10", NodeKind::kSymbol},   {"1e", NodeKind::kSymbol},
      {"1e+", NodeKind::kSymbol},    {"1.5.5", NodeKind::kSymbol},
      {"123abc", NodeKind::kSymbol}, {"kick_off_l", NodeKind::kSymbol},
      {"e5", NodeKind::kSymbol},     {"+-1", NodeKind::kSymbol},
  };
  for (const Case& c : cases) {
    SexpDocument doc;
    const std::string text = std::string("(") + c.atom + ")";
    ASSERT_EQ(doc.Parse(text), SexpError::kNone) << c.atom;
    EXPECT_EQ(doc[1].kind, c.kind) << c.atom;
  }
}

TEST(Sexp, StringsKeepParenthesesAndSpaces) {
  SexpDocument doc;
  ASSERT_EQ(doc.Parse("(say \"a (b) c\")"), SexpError::kNone);
  ASSERT_EQ(doc.size(), 3u);
  EXPECT_EQ(doc[2].kind, NodeKind::kString);
  EXPECT_EQ(doc.Text(doc[2]), "a (b) c");
  ASSERT_EQ(doc.Parse("(x \"\")"), SexpError::kNone);
  EXPECT_EQ(doc.Text(doc[2]), "");
}

TEST(Sexp, TrailingNulsAndWhitespaceAreFine) {
  SexpDocument doc;
  EXPECT_EQ(doc.Parse(std::string("(done)\0", 7)), SexpError::kNone);
  EXPECT_EQ(doc.Parse(std::string(" \t(done)\n\0\0 \0", 13)), SexpError::kNone);
  EXPECT_EQ(doc.Parse("(ok recover)\n"), SexpError::kNone);
  EXPECT_EQ(doc.Parse("\r\n(a)\r\n"), SexpError::kNone);
}

struct ErrorCase {
  std::string text;
  SexpError error;
  uint32_t position;
};

TEST(Sexp, RejectionsCarryTheirPosition) {
  const ErrorCase cases[] = {
      {"", SexpError::kEmpty, 0},
      {"   \n", SexpError::kEmpty, 0},
      {std::string("\0\0", 2), SexpError::kEmpty, 0},
      {"(dash 100", SexpError::kUnbalancedOpen, 0},
      {"(a (b c)", SexpError::kUnbalancedOpen, 0},
      {"(a (b c) (d", SexpError::kUnbalancedOpen, 9},
      {"(dash 100))", SexpError::kUnbalancedClose, 10},
      {")", SexpError::kUnbalancedClose, 0},
      {"(say \"hi)", SexpError::kUnterminatedString, 5},
      {std::string("(dash\0 100)", 11), SexpError::kEmbeddedNul, 5},
      {std::string("(dash 100)\0(turn 5)", 19), SexpError::kEmbeddedNul, 10},
      {std::string("(say \"a\0b\")", 11), SexpError::kEmbeddedNul, 7},
      {"(dash \x01)", SexpError::kInvalidByte, 6},
      {"(dash \xc3\xa9)", SexpError::kInvalidByte, 6},
      {"(a)\x7f", SexpError::kInvalidByte, 3},
      {"dash", SexpError::kTopLevelAtom, 0},
      {"(a) b", SexpError::kTopLevelAtom, 4},
      {"\"x\"", SexpError::kTopLevelAtom, 0},
  };
  for (const ErrorCase& c : cases) {
    SexpDocument doc;
    EXPECT_EQ(doc.Parse(c.text), c.error) << c.text;
    EXPECT_EQ(doc.error_position(), c.position) << c.text;
    EXPECT_EQ(doc.size(), 0u);
  }
}

TEST(Sexp, LimitsBoundDepthNodesAndSize) {
  SexpDocument doc;
  EXPECT_EQ(doc.Parse(std::string(60000, '(')), SexpError::kTooDeep);
  EXPECT_EQ(doc.error_position(), 32u);
  std::string deep32 = std::string(32, '(') + std::string(32, ')');
  EXPECT_EQ(doc.Parse(deep32), SexpError::kNone);
  EXPECT_EQ(doc.Parse("(" + deep32 + ")"), SexpError::kTooDeep);

  std::string many = "(";
  for (int i = 0; i < 20000; ++i) many += "a ";
  many += ")";
  EXPECT_EQ(doc.Parse(many), SexpError::kTooManyNodes);

  EXPECT_EQ(doc.Parse(std::string(65536, ' ')), SexpError::kTooLong);
  SexpLimits small;
  small.max_bytes = 8;
  EXPECT_EQ(doc.Parse("(dash 100)", small), SexpError::kTooLong);
  small.max_bytes = 100;
  small.max_nodes = 2;
  EXPECT_EQ(doc.Parse("(dash 100)", small), SexpError::kTooManyNodes);
  small.max_nodes = 3;
  EXPECT_EQ(doc.Parse("(dash 100)", small), SexpError::kNone);
}

TEST(Sexp, ReuseKeepsWorking) {
  SexpDocument doc;
  ASSERT_EQ(doc.Parse("(a (b) c)"), SexpError::kNone);
  ASSERT_EQ(doc.Parse("(x"), SexpError::kUnbalancedOpen);
  ASSERT_EQ(doc.Parse("(y)"), SexpError::kNone);
  EXPECT_EQ(doc.size(), 2u);
  EXPECT_EQ(doc.Text(doc[1]), "y");
}

TEST(Sexp, DescribeNamesEveryError) {
  for (int e = 0; e <= static_cast<int>(SexpError::kListTooLong); ++e) {
    EXPECT_STRNE(Describe(static_cast<SexpError>(e)), "unknown error");
  }
}

}  // namespace
}  // namespace mimic::rcss

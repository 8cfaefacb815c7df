#include "rules/preprocessor.h"

#include <gtest/gtest.h>

namespace semloc::rules {
namespace {

// The texts of the tokens of `text` after preprocessing, without the final
// kEnd (an error as "error:message").
std::vector<std::string> Expanded(const std::string& text) {
  std::vector<std::string> out;
  for (const Token& t : Preprocess(Tokenize(text))) {
    if (t.kind == TokenKind::kEnd) break;
    out.push_back((t.kind == TokenKind::kError ? "error:" : "") + t.text);
  }
  return out;
}

using Tokens = std::vector<std::string>;

TEST(PreprocessorTest, ObjectMacrosAreReplacedWhereTheyAreUsed) {
  EXPECT_EQ(Expanded("#define LIMIT 10\n#define BOUND LIMIT + 1\nr(BOUND).\n"),
            (Tokens{"r", "(", "10", "+", "1", ")", "."}));
  // Located at the use; a macro is not expanded inside itself; #undef ends it.
  std::vector<Token> t = Preprocess(Tokenize("#define X X + 1\n\n  r(X).\n#undef X\nX"));
  ASSERT_GE(t.size(), 8u);
  EXPECT_EQ(t[2].text, "X");
  EXPECT_EQ(t[2].line, 3);
  EXPECT_EQ(t[2].column, 5);
  EXPECT_EQ(t[3].text, "+");
  EXPECT_EQ(t[3].column, 5);
  EXPECT_EQ(t[7].text, "X");  // after #undef
  EXPECT_EQ(t[7].line, 5);
}

// cpp sees `c.REL` as three tokens: each part of a qualified name that is a
// macro for one name is replaced; other macros leave the part as written.
TEST(PreprocessorTest, MacrosForNamesAreReplacedInsideQualifiedNames) {
  EXPECT_EQ(Expanded("#define REL edge\n#define INST g\n#define TWO a b\n"
                     "INST.REL(1). INST.sub.TWO(2). REL(3).\n"),
            (Tokens{"g.edge", "(", "1", ")", ".", "g.sub.TWO", "(", "2", ")", ".", "edge", "(", "3",
                    ")", "."}));
  // A macro standing for itself through another ends the chase.
  EXPECT_EQ(Expanded("#define A B\n#define B A\nx.A\n"), (Tokens{"x.A"}));
}

TEST(PreprocessorTest, ConditionalsKeepOrDropTheirLinesAndNest) {
  EXPECT_EQ(
      Expanded("#define A\n#ifdef A\na.\n#ifndef A\nb.\n#else\nc.\n#endif\n#else\nd.\n#endif\n"
               "#if 0\ne.\n#endif\n#if 1\nf.\n#endif\n"),
      (Tokens{"a", ".", "c", ".", "f", "."}));
  // Directives in a dropped block do nothing.
  EXPECT_EQ(Expanded("#ifdef NOPE\n#define Q 1\n#error no\n#endif\nQ"), (Tokens{"Q"}));
}

TEST(PreprocessorTest, IncludeBecomesADotIncludeAndLineMarkersArePassedOver) {
  EXPECT_EQ(Expanded("# 1 \"x.dl\"\n#include \"lib/a.dl\"\n#include <b.dl>\n#pragma once\n#\n"),
            (Tokens{"include", "lib/a.dl", "include", "b.dl"}));
  std::vector<Token> t = Preprocess(Tokenize("#include \"a.dl\"\n"));
  EXPECT_EQ(t[0].kind, TokenKind::kDirective);
  EXPECT_EQ(t[1].kind, TokenKind::kString);
  EXPECT_EQ(t[1].text, "a.dl");
}

TEST(PreprocessorTest, WhatIsNotSupportedIsAnErrorAtTheDirective) {
  EXPECT_EQ(Expanded("#define F(x) x\n")[0],
            "error:function-like macros (#define F(...)) are not supported\nhelp: define a "
            "relation or a .functor instead");
  auto starts = [](const std::string& text, const std::string& prefix) {
    return text.starts_with(prefix);
  };
  EXPECT_PRED2(starts, Expanded("#if X > 1\n#endif\n")[0],
               "error:#if with an expression is not supported\nhelp: ");
  EXPECT_PRED2(starts, Expanded("#endif\n")[0], "error:#endif without #if\nhelp: ");
  EXPECT_PRED2(starts, Expanded("#ifdef A\n")[0], "error:#ifdef is not closed\nhelp: ");
  EXPECT_PRED2(starts, Expanded("#error stop\n")[0],
               "error:preprocessor directive '#error' is not supported\nhelp: ");
  // A '#' that does not start a line is the lexer's error, as before.
  EXPECT_EQ(Expanded("r(1). #define A 1\n")[5], "error:unexpected character '#'");
  std::vector<Token> t = Preprocess(Tokenize("\n  #bogus\n"));
  EXPECT_EQ(t[0].line, 2);
  EXPECT_EQ(t[0].column, 3);
}

TEST(PreprocessorTest, CommentsInDirectiveLinesAreRemovedAndSkippedBlocksReportNothing) {
  EXPECT_EQ(Expanded("#if 0 // off\na.\n#endif /* done */\n#define N /* a\nb */ 2 // two\nN\n"),
            (Tokens{"2"}));
  EXPECT_EQ(Expanded("#include \"a//b.dl\" // the file\n"), (Tokens{"include", "a//b.dl"}));
  EXPECT_EQ(Expanded("#if 0\n#if X > 1\n#elif Y\n#endif\n#endif\nok"), (Tokens{"ok"}));
}

TEST(PreprocessorTest, AMacroChainDeeperThanTheLimitIsAnErrorNotACrash) {
  std::string text;
  for (int i = 0; i < 50000; ++i)
    text += "#define M" + std::to_string(i) + " M" + std::to_string(i + 1) + "\n";
  text += "M0\n";
  Tokens out = Expanded(text);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].starts_with("error:macro expansion nested deeper than 256 macros")) << out[0];
}

TEST(PreprocessorTest, AMacroChainThatDoublesStopsAtTheLimit) {
  std::string text;
  for (int i = 0; i < 30; ++i)
    text += "#define M" + std::to_string(i) + " M" + std::to_string(i + 1) + " M" +
            std::to_string(i + 1) + "\n";
  text += "M0\n";
  Tokens out = Expanded(text);
  ASSERT_FALSE(out.empty());
  EXPECT_LE(out.size(), 1'000'001u);
  EXPECT_TRUE(out.back().starts_with("error:macro expansion makes more than 1000000 tokens"))
      << out.back();
}

}  // namespace
}  // namespace semloc::rules

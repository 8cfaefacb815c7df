#include "rules/lexer.h"

#include <gtest/gtest.h>

namespace semloc::rules {
namespace {

std::vector<std::string> Texts(const std::vector<Token>& tokens) {
  std::vector<std::string> out;
  for (const Token& t : tokens) out.push_back(t.text);
  return out;
}

TEST(LexerTest, SplitsRuleIntoTokensWithPositions) {
  std::vector<Token> t = Tokenize("path(x, z) :- path(x, y), edge(y, z).");
  std::vector<std::string> want = {"path", "(", "x", ",",    "z", ")", ":-", "path", "(", "x", ",",
                                   "y",    ")", ",", "edge", "(", "y", ",",  "z",    ")", ".", ""};
  EXPECT_EQ(Texts(t), want);
  EXPECT_EQ(t[6].kind, TokenKind::kPunct);
  EXPECT_EQ(t[6].column, 12);
  EXPECT_EQ(t.back().kind, TokenKind::kEnd);
}

TEST(LexerTest, SkipsBothCommentStylesAndTracksLines) {
  std::vector<Token> t = Tokenize("// one\n/* two\n three */ a /* x */ b\n  c");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].text, "a");
  EXPECT_EQ(t[0].line, 3);
  EXPECT_EQ(t[0].column, 11);
  EXPECT_EQ(t[2].text, "c");
  EXPECT_EQ(t[2].line, 4);
  EXPECT_EQ(t[2].column, 3);
}

TEST(LexerTest, DirectivesNumbersFloatsAndStrings) {
  std::vector<Token> t = Tokenize(".decl 42 0x1F 1.5 2e3 \"a\\\"b\\n\" <= != <:");
  EXPECT_EQ(t[0].kind, TokenKind::kDirective);
  EXPECT_EQ(t[0].text, "decl");
  EXPECT_EQ(t[1].kind, TokenKind::kNumber);
  EXPECT_EQ(t[2].kind, TokenKind::kNumber);
  EXPECT_EQ(t[2].text, "0x1F");
  EXPECT_EQ(t[3].kind, TokenKind::kFloat);
  EXPECT_EQ(t[4].kind, TokenKind::kFloat);
  EXPECT_EQ(t[5].kind, TokenKind::kString);
  EXPECT_EQ(t[5].text, "a\"b\n");
  EXPECT_EQ(t[6].text, "<=");
  EXPECT_EQ(t[7].text, "!=");
  EXPECT_EQ(t[8].text, "<:");
}

TEST(LexerTest, RuleEndFollowedByNumberIsNotAFloat) {
  std::vector<Token> t = Tokenize("p(1).");
  EXPECT_EQ(Texts(t), (std::vector<std::string>{"p", "(", "1", ")", ".", ""}));
}

TEST(LexerTest, ReportsBadCharactersAndUnterminatedTexts) {
  std::vector<Token> t = Tokenize("a # b");
  ASSERT_GE(t.size(), 3u);
  EXPECT_EQ(t[1].kind, TokenKind::kError);
  EXPECT_EQ(t[1].column, 3);
  EXPECT_EQ(t[2].text, "b");
  EXPECT_EQ(Tokenize("\"abc")[0].kind, TokenKind::kError);
  EXPECT_EQ(Tokenize("/* abc")[0].kind, TokenKind::kError);
  EXPECT_EQ(Tokenize("\"a\\qb\"")[0].kind, TokenKind::kError);
}

TEST(LexerTest, QualifiedNamesAreOneIdentifier) {
  // a.b (component instance a's relation b) is one name; a dot with space
  // around it, or before a digit or the end, ends a statement.
  std::vector<Token> t = Tokenize("g.sub.path(x) :- e(x). f(y).\nr(1).");
  ASSERT_GE(t.size(), 4u);
  EXPECT_EQ(t[0].kind, TokenKind::kIdentifier);
  EXPECT_EQ(t[0].text, "g.sub.path");
  std::vector<std::string> texts;
  for (const Token& x : t) texts.push_back(x.text);
  EXPECT_EQ(texts, (std::vector<std::string>{"g.sub.path", "(", "x", ")", ":-", "e", "(",
                                             "x",          ")", ".", "f", "(",  "y", ")",
                                             ".",          "r", "(", "1", ")",  ".", ""}));
}

TEST(TokenCursorTest, PeeksTakesAndStopsAtTheEnd) {
  TokenCursor c("p(x) :- q.");
  EXPECT_TRUE(c.IsIdent("p"));
  EXPECT_TRUE(c.IsPunct("(", 1));
  EXPECT_FALSE(c.IsPunct("p"));
  EXPECT_EQ(c.Take().text, "p");
  EXPECT_EQ(c.position(), 1u);
  size_t save = c.position();
  c.Take();
  c.Take();
  EXPECT_TRUE(c.IsPunct(")"));
  c.Seek(save);  // backtracking
  EXPECT_TRUE(c.IsPunct("("));
  EXPECT_EQ(c.TokenAt(4).text, ":-");
  EXPECT_EQ(c.Peek(100).kind, TokenKind::kEnd);  // past the end: the kEnd token
  while (!c.AtEnd()) c.Take();
  EXPECT_EQ(c.position(), c.token_count() - 1);
  EXPECT_EQ(c.Take().kind, TokenKind::kEnd);  // never moves past kEnd
  EXPECT_EQ(c.position(), c.token_count() - 1);
  c.Seek(1000);
  EXPECT_TRUE(c.AtEnd());
  TokenCursor empty("");
  EXPECT_TRUE(empty.AtEnd());
  EXPECT_EQ(empty.token_count(), 1u);
}

}  // namespace
}  // namespace semloc::rules

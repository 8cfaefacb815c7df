#include "rules/authoring/formatter.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/text.h"
#include "support/process.h"

namespace semloc::rules::authoring {
namespace {

std::string Format(const std::string& text) { return FormatProgram(text, "t.dl"); }

TEST(FormatterTest, CanonicalSpacingOnOneLine) {
  EXPECT_EQ(Format(".decl  p( x :symbol,y: number )\n"
                   "p( X,Y ) :-q(X) ,! r( X ),Y=-1+ 2*@f( X ),Y!=3 .\n"),
            ".decl p(x: symbol, y: number)\n"
            "p(X, Y) :- q(X), !r(X), Y = -1 + 2 * @f(X), Y != 3.\n");
  EXPECT_EQ(Format(".functor f(a:float):number\n.input p(filename = \"p.tsv\")\n"),
            ".functor f(a: float): number\n.input p(filename=\"p.tsv\")\n");
  EXPECT_EQ(Format("c(N) :- N = count:{p(_, _)}, N > -(2).\n"),
            "c(N) :- N = count : { p(_, _) }, N > -(2).\n");
}

TEST(FormatterTest, WordOperatorsAreSpacedAsOperators) {
  EXPECT_EQ(
      Format(".decl r(x: number)\nr(Y) :- r(X), Y = X band -2 lor(X bshl -1), lnot(X) = 0.\n"),
      ".decl r(x: number)\nr(Y) :- r(X), Y = X band -2 lor (X bshl -1), lnot (X) = 0.\n");
  // A relation may be named like a binary word operator.
  EXPECT_EQ(Format(".decl land(x: number)\nland(1).\nland(X band 1) :- land(X).\n"),
            ".decl land(x: number)\nland(1).\nland(X band 1) :- land(X).\n");
}

TEST(FormatterTest, LeavesProgramsWithPreprocessorLinesAsTheyAre) {
  try {
    Format("#define N 1\n.decl r(x: number)\nr(N).\n");
    ADD_FAILURE() << "formatted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("t.dl:1:1: rules fmt does not format programs with "
                                         "preprocessor lines ('#...')"),
              std::string::npos)
        << e.what();
  }
}

TEST(FormatterTest, LongRulesBreakAfterTheNeckAndFillTheBody) {
  std::string formatted = Format(
      "rejected(D, cat(\"a long reason text that goes on and on \", L, \" and on \", L, "
      "\" and even further \", L)) :- det(D, L, _, _, _), known_class(L), !is_moving(L), "
      "!is_landmark_class(L), mounting_range(L, Lo, Hi), (Lo < 1.0 ; Hi > 2.0).\n");
  EXPECT_EQ(formatted,
            "rejected(D, cat(\"a long reason text that goes on and on \", L, \" and on \", L, "
            "\" and even further \",\n"
            "                L)) :-\n"
            "  det(D, L, _, _, _), known_class(L), !is_moving(L), !is_landmark_class(L),\n"
            "  mounting_range(L, Lo, Hi), (Lo < 1.0 ; Hi > 2.0).\n");
}

TEST(FormatterTest, KeepsCommentsAndAtMostOneBlankLine) {
  std::string in =
      "// header\n\n\n\n"
      ".decl p(x: symbol)  // trailing\n"
      "/* block */\n"
      "p(\"a\").\n"
      "q(X) :- // why\n"
      "  p(X),\n"
      "  // own line\n"
      "  p(X).\n"
      ".decl q(x: symbol)\n"
      "// the end\n";
  std::string out = Format(in);
  EXPECT_EQ(out,
            "// header\n\n"
            ".decl p(x: symbol)  // trailing\n"
            "/* block */\n"
            "p(\"a\").\n"
            "q(X) :-  // why\n"
            "  p(X),\n"
            "  // own line\n"
            "  p(X).\n"
            ".decl q(x: symbol)\n"
            "// the end\n");
  EXPECT_EQ(Format(out), out);
}

// Found by tools/fuzz (fuzz_rules_program): a clause on the line of the
// directive before it was printed as part of the directive, and formatting
// that output again moved the clause's second line.
TEST(FormatterTest, AClauseOnADirectivesLineGetsALineOfItsOwn) {
  const std::string formatted = Format(
      ".decl a(x:number) a(1).\n"
      ".decl c(x:number) brie c(X) :- a(X).\n"
      ".output c a(2).\n"
      ".output a, c(IO=stdout) d(1).\n"
      ".functor f(x: number): number d(2).\n"
      ".decl d(x: number)\n");
  EXPECT_EQ(formatted,
            ".decl a(x: number)\n"
            "a(1).\n"
            ".decl c(x: number) brie\n"
            "c(X) :- a(X).\n"
            ".output c\n"
            "a(2).\n"
            ".output a, c(IO=stdout)\n"
            "d(1).\n"
            ".functor f(x: number): number\n"
            "d(2).\n"
            ".decl d(x: number)\n");
  EXPECT_EQ(Format(formatted), formatted);
}

TEST(FormatterTest, ComponentBodiesAreIndentedAndTypeListsTight) {
  const std::string formatted = Format(
      ".comp Graph < N > {  .decl edge(a: N, b: N)\n"
      "  // closure\n"
      "path(x,y):-edge(x,y). .decl path(a: N, b: N)\n"
      ".comp Inner { .decl q(x: number) q(1). }\n"
      "}\n"
      ".comp R<N>:Graph<N>\n{ .override path path(x, y) :- edge(y, x). }\n"
      ".init g = Graph < number >\n");
  EXPECT_EQ(formatted,
            ".comp Graph<N> {\n"
            "  .decl edge(a: N, b: N)\n"
            "  // closure\n"
            "  path(x, y) :- edge(x, y).\n"
            "  .decl path(a: N, b: N)\n"
            "  .comp Inner {\n"
            "    .decl q(x: number)\n"
            "    q(1).\n"
            "  }\n"
            "}\n"
            ".comp R<N> : Graph<N> {\n"
            "  .override path\n"
            "  path(x, y) :- edge(y, x).\n"
            "}\n"
            ".init g = Graph<number>\n");
  EXPECT_EQ(Format(formatted), formatted);
  // A comment before a body's '}' is the body's; a trailing comment after the
  // last directive stays on its line.
  EXPECT_EQ(Format(".comp C {\n.decl r(x: number)\n// last\n}\n.init c = C\n.output c.r // out\n"),
            ".comp C {\n  .decl r(x: number)\n  // last\n}\n.init c = C\n.output c.r  // out\n");
  // An aggregate's braces are not a component's.
  EXPECT_EQ(Format(".comp C { .decl n(x: number) n(c) :- c = count : { n(_) }. }\n"),
            ".comp C {\n  .decl n(x: number)\n  n(c) :- c = count : { n(_) }.\n}\n");
}

TEST(FormatterTest, TokensKeepTheirSpelling) {
  EXPECT_EQ(Format(".decl p(x: symbol, n: number)\np(\"a\\\"b\\n\", 0x1F).\n"),
            ".decl p(x: symbol, n: number)\np(\"a\\\"b\\n\", 0x1F).\n");
}

TEST(FormatterTest, TextThatDoesNotParseIsAnInputErrorWithLocation) {
  try {
    Format(".decl p(x: symbol)\np(X :- q.\n");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("t.dl:2:"), std::string::npos) << e.what();
  }
}

// Every shipped rule set: formatting keeps the program (FormatProgram checks
// the round trip itself and throws otherwise) and is idempotent.
TEST(FormatterTest, ShippedRuleSetsRoundTripAndAreIdempotent) {
  for (const char* name :
       {"ontology.dl", "contextual_map.dl", "geometry.dl", "context.dl", "plausibility.dl"}) {
    std::string path = semloc::testing::SourcePath(std::string("rules/") + name);
    std::string once = FormatProgram(ReadFile(path), path);
    EXPECT_EQ(FormatProgram(once, path), once) << name;
    for (size_t begin = 0, end; begin < once.size(); begin = end + 1) {
      end = once.find('\n', begin);
      std::string line = once.substr(begin, end - begin);
      bool has_string_or_comment =
          line.find('"') != std::string::npos || line.find("//") != std::string::npos;
      if (!has_string_or_comment) {
        EXPECT_LE(line.size(), 100u) << name << ": " << line;
      }
    }
  }
}

TEST(UnifiedDiffTest, ShowsChangedLinesWithContext) {
  EXPECT_EQ(UnifiedDiff("a\nb\n", "a\nb\n", "f.dl"), "");
  EXPECT_EQ(UnifiedDiff("a\nb\nc\n", "a\nB\nc\n", "f.dl"),
            "--- a/f.dl\n+++ b/f.dl\n@@ -1,3 +1,3 @@\n a\n-b\n+B\n c\n");
}

}  // namespace
}  // namespace semloc::rules::authoring

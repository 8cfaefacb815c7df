#include "rules/authoring/linter.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "support/process.h"

namespace semloc::rules::authoring {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

std::vector<std::string> Messages(const LintResult& r) {
  std::vector<std::string> out;
  for (const Diagnostic& d : r.diagnostics.diagnostics())
    out.push_back(d.location.ToString() + ": " + d.message);
  return out;
}

bool Has(const std::vector<std::string>& messages, const std::string& part) {
  for (const std::string& m : messages) {
    if (m.find(part) != std::string::npos) return true;
  }
  return false;
}

TEST(LinterTest, FindsEveryKindOfProblem) {
  std::string dir = MakeTempDir("semloc-lint");
  WriteFile(dir + "/p.dl",
            ".decl edge(a: number, b: number)\n"
            ".input edge\n"
            ".decl never(a: number)\n"
            ".decl ghost(a: number)\n"
            ".decl path(a: number, b: number)\n"
            ".output path\n"
            "path(A, B) :- edge(A, B).\n"
            "path(X, Y) :- edge(X, Y).\n"
            "path(A, C) :- path(A, B), ghost(C), edge(B, C).\n"
            ".decl lonely(a: number)\n"
            "lonely(A) :- edge(A, B).\n"
            ".decl out(a: number)\n"
            ".output out\n");
  LintResult r = LintPrograms({dir + "/p.dl"});
  std::vector<std::string> m = Messages(r);
  std::string p = dir + "/p.dl";
  EXPECT_TRUE(Has(m, p + ":3:7: relation 'never' is declared and never used")) << m.size();
  EXPECT_TRUE(Has(m, p + ":8:1: this rule duplicates the rule at " + p + ":7:1"));
  EXPECT_TRUE(Has(m, p + ":9:27: this rule can never fire: nothing fills 'ghost'"));
  EXPECT_TRUE(Has(m, p + ":11:22: variable 'B' occurs only once"));
  EXPECT_TRUE(Has(m, p + ":13:9: '.output out' but no rule or fact derives it"));
  EXPECT_FALSE(Has(m, "'path' is declared and never used"));
  EXPECT_EQ(r.warning_count(), 5u);
  EXPECT_NE(r.diagnostics.Render(r.sources).find("^"), std::string::npos);
}

TEST(LinterTest, HostFedProgramsAndFilesCheckedTogether) {
  std::string dir = MakeTempDir("semloc-lint-host");
  // No .input: det is filled by the host. lib.dl declares for its includers.
  WriteFile(dir + "/lib.dl", ".decl det(id: symbol)\n.decl spare(id: symbol)\n");
  WriteFile(dir + "/main.dl",
            ".include \"lib.dl\"\n"
            ".decl ok(id: symbol)\n"
            "ok(D) :- det(D).\n"
            ".decl derived_empty(id: symbol)\n"
            "derived_empty(D) :- det(D), derived_empty(D).\n"
            ".decl uses(id: symbol)\n"
            "uses(D) :- derived_empty(D).\n");
  std::vector<std::string> alone = Messages(LintPrograms({dir + "/lib.dl"}));
  EXPECT_TRUE(Has(alone, "'det' is declared and never used"));
  std::vector<std::string> together = Messages(LintPrograms({dir + "/lib.dl", dir + "/main.dl"}));
  EXPECT_FALSE(Has(together, "'det' is declared and never used"));
  EXPECT_TRUE(Has(together, "'spare' is declared and never used"));
  EXPECT_TRUE(Has(together,
                  "main.dl:7:12: this rule can never fire: nothing fills "
                  "'derived_empty' (none of its rules can fire)"));
  // Only the files given are reported on, not their includes.
  std::vector<std::string> main_only = Messages(LintPrograms({dir + "/main.dl"}));
  EXPECT_FALSE(Has(main_only, "spare"));
}

TEST(LinterTest, AnEqrelRelationIsFilledByTheHostNotByItsClosureRules) {
  std::string dir = MakeTempDir("semloc-lint-eqrel");
  WriteFile(dir + "/same.dl",
            ".decl place(p: symbol)\n.decl same(a: symbol, b: symbol) eqrel\n"
            ".decl apart(a: symbol, b: symbol)\n.output apart\n"
            "apart(A, B) :- place(A), place(B), !same(A, B).\n"
            ".decl joined(a: symbol, b: symbol)\n.output joined\n"
            "joined(A, B) :- same(A, B), A != B.\n");
  std::vector<std::string> m = Messages(LintPrograms({dir + "/same.dl"}));
  EXPECT_FALSE(Has(m, "never fire")) << ::testing::PrintToString(m);
  // With an .input elsewhere the host fills nothing: then it is reported.
  WriteFile(dir + "/fed.dl",
            ".decl src(a: symbol)\n.input src\n.decl same(a: symbol, b: symbol) eqrel\n"
            ".decl r(a: symbol)\n.output r\nr(A) :- src(A), same(A, _).\n");
  std::vector<std::string> fed = Messages(LintPrograms({dir + "/fed.dl"}));
  EXPECT_TRUE(Has(fed, "fed.dl:6:17: this rule can never fire: nothing fills 'same' (no fact"))
      << ::testing::PrintToString(fed);
}

TEST(LinterTest, AProgramThatDoesNotAnalyseIsAnInputError) {
  std::string dir = MakeTempDir("semloc-lint-bad");
  WriteFile(dir + "/bad.dl", ".decl p(x: symbol)\np(X) :- q(X).\n");
  try {
    LintPrograms({dir + "/bad.dl"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("bad.dl:2:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace semloc::rules::authoring

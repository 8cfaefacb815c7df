#include "rules/authoring/test_file.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "support/process.h"

namespace semloc::rules::authoring {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

class TestFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc-test-file");
    WriteFile(dir_ + "/prog.dl", ".decl p(x: symbol)\n");
  }
  // The message of the kInput error parsing `text` throws, or "" when none.
  std::string ErrorOf(const std::string& text) {
    try {
      ParseTestText(text, dir_ + "/t.test");
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

TEST_F(TestFileTest, ParsesCasesFactsAndExpectations) {
  TestFile f = ParseTestText(
      "rules \"prog.dl\".\n"
      "p(shared).\n"
      "case \"one\" {\n"
      "  p(a). p(\"B c\"). q(1, -2, 0.5).\n"
      "  expect p(a).\n"
      "  expect_not p(X).\n"
      "  expect_count p = 3.\n"
      "  expect_count q(1, _, _) = 1.\n"
      "}\n",
      dir_ + "/t.test");
  ASSERT_EQ(f.cases.size(), 1u);
  const TestCase& c = f.cases[0];
  EXPECT_EQ(c.name, "one");
  EXPECT_EQ(c.location.line, 3);
  ASSERT_EQ(c.setup.rule_sets.size(), 1u);
  EXPECT_EQ(c.setup.rule_sets[0].path, dir_ + "/prog.dl");
  ASSERT_EQ(c.setup.facts.size(), 4u);  // the file-wide fact first
  EXPECT_EQ(ToString(c.setup.facts[0]), "p(\"shared\")");
  EXPECT_EQ(c.setup.facts[2].args[0]->name, "B c");
  EXPECT_EQ(c.setup.facts[3].args[1]->number, -2);
  ASSERT_EQ(c.expectations.size(), 4u);
  EXPECT_EQ(c.expectations[0].kind, Expectation::Kind::kPresent);
  EXPECT_EQ(c.expectations[0].location.line, 5);
  EXPECT_EQ(c.expectations[1].kind, Expectation::Kind::kAbsent);
  EXPECT_EQ(c.expectations[1].atom.args[0]->kind, Expr::Kind::kVariable);
  EXPECT_TRUE(c.expectations[2].whole_relation);
  EXPECT_EQ(c.expectations[2].count, 3);
  EXPECT_FALSE(c.expectations[3].whole_relation);
  EXPECT_EQ(c.expectations[3].atom.args.size(), 3u);
  EXPECT_EQ(c.expectations[3].text, "expect_count q(1, _, _) = 1.");
}

TEST_F(TestFileTest, ACaseRuleSetReplacesTheFileWideOne) {
  WriteFile(dir_ + "/other.dl", "");
  TestFile f = ParseTestText(
      "rules \"prog.dl\".\n"
      "case \"a\" { expect p(x). }\n"
      "case \"b\" { rules \"other.dl\", \"prog.dl\". expect p(x). }\n",
      dir_ + "/t.test");
  ASSERT_EQ(f.cases.size(), 2u);
  EXPECT_EQ(f.cases[0].setup.rule_sets.size(), 1u);
  ASSERT_EQ(f.cases[1].setup.rule_sets.size(), 2u);
  EXPECT_EQ(f.cases[1].setup.rule_sets[0].path, dir_ + "/other.dl");
}

TEST_F(TestFileTest, SyntaxErrorsPointAtLineAndColumnWithACaret) {
  std::string e = ErrorOf(
      "rules \"prog.dl\".\n"
      "case \"a\" {\n"
      "  expect p(x.\n"
      "}\n");
  EXPECT_NE(e.find("t.test:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("^"), std::string::npos) << e;
}

TEST_F(TestFileTest, ReportsEveryBrokenStatementOfTheFile) {
  std::string e = ErrorOf(
      "rules \"prog.dl\".\n"
      "case \"a\" {\n"
      "  expekt p(x).\n"
      "  expect_count p = many.\n"
      "  p(X).\n"
      "}\n");
  EXPECT_NE(e.find("t.test:3:3"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'expect'"), std::string::npos) << e;
  EXPECT_NE(e.find("t.test:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("t.test:5:5: error: a given fact must be ground"), std::string::npos) << e;
}

// Found by tools/fuzz (fuzz_rules_test_file): a '}' outside every case, as in
// a JSON file passed by mistake, made the parser loop forever.
TEST_F(TestFileTest, ABraceThatClosesNoCaseIsAnErrorNotAHang) {
  std::string e = ErrorOf(
      "rules \"prog.dl\".\n"
      "}\n"
      "case \"a\" { p(a). expect p(a). }\n"
      "{\"min\": [0.0, 0.0]}\n");
  EXPECT_NE(e.find("t.test:2:1: error: a '}' that closes no case"), std::string::npos) << e;
  EXPECT_NE(e.find("t.test:4:"), std::string::npos) << e;
}

TEST_F(TestFileTest, AMissingRuleSetIsAClearError) {
  std::string e = ErrorOf("case \"a\" { rules \"prg.dl\". expect p(x). }\n");
  EXPECT_NE(e.find("t.test:1:18: error: the rule set 'prg.dl' does not exist"), std::string::npos)
      << e;
  EXPECT_NE(e.find("did you mean 'prog.dl'"), std::string::npos) << e;
}

TEST_F(TestFileTest, ACaseNeedsARuleSetAnExpectationAndAUniqueName) {
  EXPECT_NE(ErrorOf("case \"a\" { expect p(x). }\n").find("names no rule set"), std::string::npos);
  EXPECT_NE(ErrorOf("rules \"prog.dl\".\ncase \"a\" { p(x). }\n").find("expects nothing"),
            std::string::npos);
  EXPECT_NE(ErrorOf("rules \"prog.dl\".\ncase \"a\" { expect p(x). }\n"
                    "case \"a\" { expect p(y). }\n")
                .find("t.test:3:1: error: a second case named \"a\""),
            std::string::npos);
  EXPECT_NE(ErrorOf("rules \"prog.dl\".\ncase \"a\" { expect p(x).\n").find("is not closed"),
            std::string::npos);
  EXPECT_NE(ErrorOf("rules \"prog.dl\".\n").find("no test case"), std::string::npos);
}

}  // namespace
}  // namespace semloc::rules::authoring

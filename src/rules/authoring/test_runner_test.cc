#include "rules/authoring/test_runner.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "support/process.h"

namespace semloc::rules::authoring {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

constexpr const char* kPath =
    ".decl edge(a: symbol, b: symbol)\n"
    ".decl path(a: symbol, b: symbol)\n"
    "path(A, B) :- edge(A, B).\n"
    "path(A, C) :- path(A, B), edge(B, C).\n"
    ".decl blocked(a: symbol)\n"
    ".decl open(a: symbol)\n"
    "open(A) :- edge(A, _), !blocked(A).\n"
    ".decl unused_rule(a: symbol)\n"
    "unused_rule(A) :- blocked(A), edge(A, A).\n";

class TestRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc-test-runner");
    WriteFile(dir_ + "/path.dl", kPath);
  }
  TestReport Run(const std::string& test_text, TestRunOptions options = {}) {
    WriteFile(dir_ + "/t.test", test_text);
    TestRunner runner(options);
    return runner.Run({ParseTestFile(dir_ + "/t.test")});
  }
  std::string dir_;
};

TEST_F(TestRunnerTest, PassingAndFailingCasesWithMissingAndUnexpectedTuples) {
  TestReport r =
      Run("rules \"path.dl\".\n"
          "edge(a, b). edge(b, c).\n"
          "case \"reachability\" {\n"
          "  expect path(a, c).\n"
          "  expect_not path(c, a).\n"
          "  expect_count path = 3.\n"
          "}\n"
          "case \"wrong on purpose\" {\n"
          "  expect path(c, a).\n"
          "  expect_not path(a, c).\n"
          "  expect_count path(a, _) = 1.\n"
          "}\n");
  ASSERT_EQ(r.cases.size(), 2u);
  EXPECT_EQ(r.passed, 1u);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_TRUE(r.cases[0].passed);
  const CaseResult& bad = r.cases[1];
  EXPECT_FALSE(bad.passed);
  ASSERT_EQ(bad.failures.size(), 3u);
  EXPECT_EQ(bad.failures[0].missing, std::vector<std::string>{"path(\"c\", \"a\")"});
  EXPECT_EQ(bad.failures[0].location.line, 9);
  ASSERT_EQ(bad.failures[1].unexpected.size(), 1u);
  EXPECT_EQ(bad.failures[1].unexpected[0].tuple, "path(\"a\", \"c\")");
  // The proof tree names the recursive rule and its premises.
  const std::string& proof = bad.failures[1].unexpected[0].proof_text;
  EXPECT_NE(proof.find("path.dl:4:1"), std::string::npos) << proof;
  EXPECT_NE(proof.find("edge(\"b\", \"c\")  [input fact]"), std::string::npos) << proof;
  EXPECT_EQ(bad.failures[2].message, "expected 1 of path(\"a\", _), found 2");
  ASSERT_EQ(bad.failures[2].unexpected.size(), 2u);

  std::string text = FormatReportText(r, false);
  EXPECT_NE(text.find("FAIL wrong on purpose"), std::string::npos) << text;
  EXPECT_NE(text.find("missing:    path(\"c\", \"a\")"), std::string::npos) << text;
  EXPECT_EQ(text.substr(text.size() - 19), "1 passed, 1 failed\n");
}

TEST_F(TestRunnerTest, CasesRunInIsolation) {
  TestReport r =
      Run("rules \"path.dl\".\n"
          "case \"one\" { edge(a, b). expect path(a, b). }\n"
          "case \"two\" { edge(x, y). expect_count path = 1. expect_not edge(a, b). }\n");
  EXPECT_EQ(r.passed, 2u) << FormatReportText(r, false);
}

TEST_F(TestRunnerTest, CoverageCountsTheCasesThatMadeEachRuleFire) {
  TestReport r =
      Run("rules \"path.dl\".\n"
          "case \"one step\" { edge(a, b). expect path(a, b). }\n"
          "case \"two steps\" { edge(a, b). edge(b, c). blocked(a). expect path(a, c). }\n");
  ASSERT_EQ(r.rules.size(), 4u);
  EXPECT_EQ(r.rules[0].location.line, 3);
  EXPECT_EQ(r.rules[0].cases, 2);  // path :- edge
  EXPECT_EQ(r.rules[1].cases, 1);  // the recursive rule
  EXPECT_EQ(r.rules[2].cases, 2);  // open
  EXPECT_EQ(r.rules[3].cases, 0);  // unused_rule
  EXPECT_DOUBLE_EQ(r.CoveragePercent(), 75.0);
  std::string text = FormatReportText(r, true);
  // The rule's file is shown relative to the working folder when inside it.
  const std::string heading = "rules never fired:\n  ";
  const size_t at = text.find(heading);
  ASSERT_NE(at, std::string::npos) << text;
  const size_t from = at + heading.size();
  const std::string line = text.substr(from, text.find('\n', from) - from);
  EXPECT_NE(line.find("/path.dl:9:1  unused_rule(A)"), std::string::npos) << text;
  EXPECT_NE(text.find("coverage: 3 of 4 rules fired (75.0%)"), std::string::npos) << text;
  nlohmann::json j = FormatReportJson(r, true);
  EXPECT_DOUBLE_EQ(j["coverage"]["percent"].get<double>(), 75.0);
  EXPECT_EQ(j["coverage"]["rules"][3]["cases"], 0);
}

TEST_F(TestRunnerTest, ABrokenCaseFailsAndTheRunGoesOn) {
  WriteFile(dir_ + "/loop.dl", ".decl n(x: number)\nn(0).\nn(X + 1) :- n(X).\n");
  TestRunOptions options;
  options.engine.max_tuples = 1000;
  TestReport r =
      Run("rules \"path.dl\".\n"
          "case \"unknown relation\" { edgee(a, b). expect path(a, b). }\n"
          "case \"wrong type\" { rules \"loop.dl\". n(x). expect n(0). }\n"
          "case \"runs away\" { rules \"loop.dl\". expect n(0). }\n"
          "case \"fine\" { edge(a, b). expect path(a, b). }\n",
          options);
  ASSERT_EQ(r.cases.size(), 4u);
  EXPECT_NE(r.cases[0].error.find("t.test:2:27: error: relation 'edgee' is not declared"),
            std::string::npos)
      << r.cases[0].error;
  EXPECT_NE(r.cases[0].error.find("did you mean 'edge'"), std::string::npos);
  EXPECT_NE(r.cases[1].error.find("attribute 1 (x) of 'n' is a number"), std::string::npos)
      << r.cases[1].error;
  EXPECT_NE(r.cases[2].error.find("exceeded an engine limit"), std::string::npos)
      << r.cases[2].error;
  EXPECT_TRUE(r.cases[3].passed);
  EXPECT_EQ(r.failed, 3u);
}

TEST_F(TestRunnerTest, ARuleSetThatDoesNotLoadFailsItsCases) {
  WriteFile(dir_ + "/broken.dl", ".decl p(x: symbol)\np(X) :- q(X).\n");
  TestReport r = Run("rules \"broken.dl\".\ncase \"c\" { expect p(a). }\n");
  ASSERT_EQ(r.failed, 1u);
  EXPECT_NE(r.cases[0].error.find("the rule sets do not load"), std::string::npos);
  EXPECT_NE(r.cases[0].error.find("broken.dl:2:"), std::string::npos) << r.cases[0].error;
}

TEST_F(TestRunnerTest, RunFilterAndJunit) {
  TestRunOptions options;
  options.name_filter = "^two";
  TestReport r =
      Run("rules \"path.dl\".\n"
          "case \"one\" { expect path(a, b). }\n"
          "case \"two <&>\" { expect path(a, b). }\n",
          options);
  ASSERT_EQ(r.cases.size(), 1u);
  EXPECT_EQ(r.cases[0].name, "two <&>");
  std::string xml = FormatReportJunit(r);
  EXPECT_NE(xml.find("<testcase name=\"two &lt;&amp;&gt;\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<failure message=\"no tuple matches path(&quot;a&quot;, &quot;b&quot;)\">"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("tests=\"1\" failures=\"1\""), std::string::npos);
}

TEST_F(TestRunnerTest, FactsFilesAndFolders) {
  WriteFile(dir_ + "/facts/edge.facts", "a\tb\nb\tc\n");
  TestReport r =
      Run("rules \"path.dl\".\n"
          "case \"folder\" { given \"facts\". expect path(a, c). }\n"
          "case \"file\" { given \"facts/edge.facts\". expect_count edge = 2. }\n");
  EXPECT_EQ(r.passed, 2u) << FormatReportText(r, false);
}

TEST(FindTestFilesTest, FindsTestFilesRecursivelyAndRejectsMissingPaths) {
  std::string dir = MakeTempDir("semloc-find-tests");
  WriteFile(dir + "/b.test", "");
  WriteFile(dir + "/sub/a.test", "");
  WriteFile(dir + "/sub/x.dl", "");
  std::vector<std::string> files = FindTestFiles({dir});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0], dir + "/b.test");
  EXPECT_EQ(files[1], dir + "/sub/a.test");
  EXPECT_THROW(FindTestFiles({dir + "/nope"}), Error);
  WriteFile(dir + "/none/readme.txt", "");
  EXPECT_THROW(FindTestFiles({dir + "/none"}), Error);
}

}  // namespace
}  // namespace semloc::rules::authoring

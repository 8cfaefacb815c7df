// End-to-end tests of `semloc rules run|check|explain`, `semloc query` and
// `semloc explain` through the built binary.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/process.h"

namespace semloc::rules {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::WriteFile;

constexpr const char* kClosure =
    ".decl edge(x: number, y: number)\n.input edge\n"
    ".decl path(x: number, y: number)\n.output path\n.printsize path\n"
    "path(x, y) :- edge(x, y).\npath(x, z) :- path(x, y), edge(y, z).\n";

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class RulesCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc_rules_cli");
    WriteFile(dir_ + "/tc.dl", kClosure);
    WriteFile(dir_ + "/facts/edge.facts", "1\t2\n2\t3\n");
  }
  std::string dir_;
};

TEST_F(RulesCliTest, RunReadsFactsAndWritesCsvLikeSouffle) {
  auto r = RunSemloc({"rules", "run", dir_ + "/tc.dl", "-F", dir_ + "/facts", "-D", dir_ + "/out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadAll(dir_ + "/out/path.csv"), "1\t2\n2\t3\n1\t3\n");
  EXPECT_EQ(r.out, "path\t3\n");
}

TEST_F(RulesCliTest, RunToStdoutAndMissingFactsFileIsEmpty) {
  auto r = RunSemloc({"rules", "run", dir_ + "/tc.dl", "-F", dir_ + "/nofacts", "-D", "-"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "---------------\npath\n===============\n===============\npath\t0\n");
  EXPECT_NE(r.err.find("no facts file"), std::string::npos) << r.err;
}

TEST_F(RulesCliTest, RunawayProgramExitsWithCodeThree) {
  WriteFile(dir_ + "/n.dl", ".decl n(x: number)\n.output n\nn(0).\nn(x + 1) :- n(x).\n");
  auto r = RunSemloc({"rules", "run", dir_ + "/n.dl", "-D", dir_, "--max-iterations", "2000"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("--max-iterations"), std::string::npos) << r.err;
  auto t = RunSemloc({"rules", "run", dir_ + "/n.dl", "-D", dir_, "--max-tuples", "500"});
  EXPECT_EQ(t.exit_code, 3) << t.err;
}

TEST_F(RulesCliTest, CheckReportsDiagnosticsAndExitCode) {
  auto ok = RunSemloc({"rules", "check", dir_ + "/tc.dl"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find(": ok ("), std::string::npos);
  WriteFile(dir_ + "/bad.dl",
            ".decl a(x: number)\n.decl b(x: number)\na(x) :- b(x), !a(x).\nb(y) :- a(x).\n");
  auto bad = RunSemloc({"rules", "check", dir_ + "/bad.dl"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.dl:3:16: error: unstratifiable negation of 'a'"), std::string::npos)
      << bad.err;
  EXPECT_NE(bad.err.find("bad.dl:4:3: error: variable 'y' is not grounded"), std::string::npos)
      << bad.err;
  EXPECT_NE(bad.err.find("help: "), std::string::npos);
  auto missing = RunSemloc({"rules", "check", dir_ + "/none.dl"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("cannot read rule file"), std::string::npos) << missing.err;
}

TEST_F(RulesCliTest, ExplainPrintsProofTreeAsTextAndJson) {
  auto r = RunSemloc({"rules", "explain", dir_ + "/tc.dl", "-F", dir_ + "/facts", "path(1, 3)"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("path(1, 3)  [rule " + dir_ +
                       "/tc.dl:7:1: path(x, z) :- path(x, y), "
                       "edge(y, z).]"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("    edge(1, 2)  [input fact]"), std::string::npos) << r.out;
  auto j = RunSemloc({"rules", "explain", dir_ + "/tc.dl", "-F", dir_ + "/facts", "path(1, X)",
                      "--format", "json", "--depth", "1"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  nlohmann::json parsed = nlohmann::json::parse(j.out);
  ASSERT_EQ(parsed.size(), 2u);
  EXPECT_EQ(parsed[1]["tuple"], "path(1, 3)");
  EXPECT_EQ(parsed[1]["truncated"], true);
  auto none = RunSemloc({"rules", "explain", dir_ + "/tc.dl", "-F", dir_ + "/facts", "path(3, 1)"});
  EXPECT_EQ(none.exit_code, 2);
  auto typo = RunSemloc({"rules", "explain", dir_ + "/tc.dl", "-F", dir_ + "/facts", "pth(1, 3)"});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("did you mean 'path'"), std::string::npos) << typo.err;
}

TEST_F(RulesCliTest, QueryOverProgramAndFacts) {
  auto r = RunSemloc({"query", "--program", dir_ + "/tc.dl", "-F", dir_ + "/facts", "path(1, Y)",
                      "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "Y\n2\n3\n");
  auto bad = RunSemloc({"query", "--program", dir_ + "/tc.dl", "-F", dir_ + "/facts", "path(1 Y)"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("<query>:1:8: error"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("       ^"), std::string::npos) << bad.err;
  auto typo =
      RunSemloc({"query", "--program", dir_ + "/tc.dl", "-F", dir_ + "/facts", "pathh(1, Y)"});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("did you mean 'path'"), std::string::npos) << typo.err;
}

TEST_F(RulesCliTest, QueryRejectsMissingOrNonSqliteKb) {
  auto missing = RunSemloc({"query", "--kb", dir_ + "/none.kb", "p(X)"});
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_FALSE(missing.err.empty());
  WriteFile(dir_ + "/text.kb", "this is not a database\n");
  auto text = RunSemloc({"query", "--kb", dir_ + "/text.kb", "p(X)"});
  EXPECT_EQ(text.exit_code, 2) << text.err;
  EXPECT_NE(text.err.find("text.kb"), std::string::npos) << text.err;
  auto nothing = RunSemloc({"query", "p(X)"});
  EXPECT_EQ(nothing.exit_code, 2);
}

}  // namespace
}  // namespace semloc::rules

// `semloc rules test | fmt | lint` end to end: what a rule author sees, and
// the exit codes (0 ok, 1 failures / findings, 2 malformed input).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/process.h"

namespace semloc {
namespace {

using testing::MakeTempDir;
using testing::RunSemloc;
using testing::WriteFile;

constexpr const char* kProgram =
    ".decl edge(a: symbol, b: symbol)\n"
    ".decl path(a: symbol, b: symbol)\n"
    "path(A, B) :- edge(A, B).\n"
    "path(A, C) :- path(A, B), edge(B, C).\n";

TEST(RulesTestCliTest, ReportsFailuresWithProofTreesAndExitsOne) {
  std::string dir = MakeTempDir("semloc-rules-test-cli");
  WriteFile(dir + "/path.dl", kProgram);
  WriteFile(dir + "/path.test",
            "rules \"path.dl\".\n"
            "case \"ok\" { edge(a, b). expect path(a, b). }\n"
            "case \"bad\" { edge(a, b). edge(b, c). expect_not path(a, c). }\n");
  testing::ProcessResult r = RunSemloc({"rules", "test", dir, "--junit", dir + "/junit.xml"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("FAIL bad  (" + dir + "/path.test:3:1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unexpected: path(\"a\", \"c\")"), std::string::npos) << r.out;
  // The rule's file is named in the style of the test file's path (here
  // absolute), as one report should.
  EXPECT_NE(r.out.find(dir + "/path.dl:4:1: path(A, C) :- path(A, B), edge(B, C).]"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.substr(r.out.size() - 19), "1 passed, 1 failed\n") << r.out;
  // The report is written through OutputFile (common/output_file.h): whole,
  // and a report that cannot be written is an error naming it.
  EXPECT_TRUE(std::filesystem::exists(dir + "/junit.xml"));
  EXPECT_TRUE(testing::LeftoverTemporaries(dir).empty());
  testing::ProcessResult nowhere =
      RunSemloc({"rules", "test", dir, "--junit", dir + "/missing/junit.xml"});
  EXPECT_EQ(nowhere.exit_code, 2) << nowhere.err;
  EXPECT_NE(nowhere.err.find(dir + "/missing/junit.xml"), std::string::npos) << nowhere.err;

  testing::ProcessResult ok = RunSemloc({"rules", "test", dir, "--run", "^ok$", "--format", "json",
                                         "--coverage", "--threshold", "100"});
  EXPECT_EQ(ok.exit_code, 1) << ok.out;  // the recursive rule never fires in "ok"
  EXPECT_NE(ok.err.find("rule coverage 50.0% is below the threshold 100.0%"), std::string::npos)
      << ok.err;
  EXPECT_NE(ok.out.find("\"passed\": 1"), std::string::npos) << ok.out;
}

TEST(RulesTestCliTest, AMalformedTestFileExitsTwoAndRunsNothing) {
  std::string dir = MakeTempDir("semloc-rules-test-bad");
  WriteFile(dir + "/path.dl", kProgram);
  WriteFile(dir + "/a.test", "rules \"path.dl\".\ncase \"fine\" { expect path(a, b). }\n");
  WriteFile(dir + "/b.test", "rules \"path.dl\".\ncase \"broken\" { expect path(a, b }\n");
  testing::ProcessResult r = RunSemloc({"rules", "test", dir});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("b.test:2:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("malformed test file: no case was run"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("passed"), std::string::npos) << r.out;
}

TEST(RulesFmtCliTest, CheckShowsTheDiffAndRewritingFixesIt) {
  std::string dir = MakeTempDir("semloc-rules-fmt");
  std::string file = dir + "/p.dl";
  WriteFile(file, ".decl p(x:symbol)\np( \"a\" ).\n");
  testing::ProcessResult check = RunSemloc({"rules", "fmt", "--check", file});
  EXPECT_EQ(check.exit_code, 1);
  EXPECT_NE(check.out.find("\n-p( \"a\" ).\n"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("\n+p(\"a\").\n"), std::string::npos) << check.out;
  namespace fs = std::filesystem;
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_EQ(RunSemloc({"rules", "fmt", file}).exit_code, 0);
  testing::ProcessResult again = RunSemloc({"rules", "fmt", "--check", file});
  EXPECT_EQ(again.exit_code, 0) << again.out;
  EXPECT_EQ(again.out, "");
  // Rewritten in place as an editor would: the file keeps its permissions,
  // and no temporary is left beside it.
  EXPECT_EQ(fs::status(file).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_TRUE(testing::LeftoverTemporaries(dir).empty());
}

TEST(RulesFmtCliTest, AFileWithPreprocessorLinesIsLeftAsItIsAndTheOthersAreFormatted) {
  std::string dir = MakeTempDir("semloc-rules-fmt-pp");
  const std::string macro_text = "#define N 1\n.decl q( x:number)\nq(N).\n";
  WriteFile(dir + "/a.dl", macro_text);
  WriteFile(dir + "/b.dl", ".decl p( x:symbol)\n");
  testing::ProcessResult r = RunSemloc({"rules", "fmt", dir + "/a.dl", dir + "/b.dl"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("a.dl:1:1: not formatted: rules fmt leaves programs with preprocessor "
                       "lines ('#...') as they are"),
            std::string::npos)
      << r.err;
  testing::ProcessResult check =
      RunSemloc({"rules", "fmt", "--check", dir + "/a.dl", dir + "/b.dl"});
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;  // b.dl was formatted, a.dl is skipped
  EXPECT_EQ(check.out, "");
  std::ifstream a(dir + "/a.dl");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}), macro_text);
}

TEST(RulesLintCliTest, WarningsExitOne) {
  std::string dir = MakeTempDir("semloc-rules-lint");
  WriteFile(dir + "/p.dl", ".decl p(x: symbol)\n.decl q(x: symbol)\np(\"a\").\n");
  testing::ProcessResult r = RunSemloc({"rules", "lint", dir + "/p.dl"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("relation 'q' is declared and never used"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 warning in 1 file"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace semloc

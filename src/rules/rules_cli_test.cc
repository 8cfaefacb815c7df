// End-to-end tests of `semloc rules run|check|explain`, `semloc query` and
// `semloc explain` through the built binary.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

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

// The names of the entries of `dir`, sorted.
std::vector<std::string> EntriesOf(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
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

// -D files go through OutputFile: a write that fails half way (here the
// file size limit, as a full disk would) leaves the previous run's file as
// it was and no temporary; it used to leave the file truncated at the limit.
TEST_F(RulesCliTest, AFailedWriteLeavesThePreviousOutputFile) {
  WriteFile(dir_ + "/n.dl", ".decl n(x: number)\n.output n\nn(0).\nn(x + 1) :- n(x), x < 20000.\n");
  WriteFile(dir_ + "/out/n.csv", "previous run\n");
  // 8 blocks (4 or 8 KiB, by the shell) of the 110 KiB; SIGXFSZ ignored, so
  // the write fails with EFBIG instead of killing the process.
  auto r = semloc::testing::RunProcess(
      "/bin/sh", {"-c", "ulimit -f 8 && trap '' XFSZ && exec \"$0\" \"$@\"", SEMLOC_BINARY, "rules",
                  "run", dir_ + "/n.dl", "-D", dir_ + "/out"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(dir_ + "/out/n.csv: write failed"), std::string::npos) << r.err;
  EXPECT_EQ(ReadAll(dir_ + "/out/n.csv"), "previous run\n");
  EXPECT_EQ(EntriesOf(dir_ + "/out"), std::vector<std::string>{"n.csv"});
  // Without the limit the same run replaces it in full.
  auto ok = RunSemloc({"rules", "run", dir_ + "/n.dl", "-D", dir_ + "/out"});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ReadAll(dir_ + "/out/n.csv").substr(0, 6), "0\n1\n2\n");
}

// A filename= in a directory that does not exist is bad input naming the file.
TEST_F(RulesCliTest, AnOutputFileThatCannotBeCreatedNamesIt) {
  const std::string target = dir_ + "/no/such/dir/p.csv";
  WriteFile(dir_ + "/p.dl", ".decl p(x: number)\n.output p(filename=\"" + target + "\")\np(1).\n");
  auto r = RunSemloc({"rules", "run", dir_ + "/p.dl", "-D", dir_ + "/out"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(target + ": cannot create the output file: No such file or directory"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(target));
}

// The -D files are one set: when a later one cannot be written, an earlier
// one already written is not replaced either (it used to be), so the folder
// never mixes this run's results with the last run's.
TEST_F(RulesCliTest, OutputFilesAreReplacedAsASetOrNotAtAll) {
  const std::string bad = dir_ + "/no/such/dir/b.csv";
  WriteFile(dir_ + "/ab.dl",
            ".decl a(x: number)\n.output a\n.decl b(x: number)\n"
            ".output b(filename=\"" +
                bad + "\")\na(1).\nb(2).\n");
  WriteFile(dir_ + "/out/a.csv", "previous run\n");
  auto r = RunSemloc({"rules", "run", dir_ + "/ab.dl", "-D", dir_ + "/out"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(bad + ": cannot create the output file"), std::string::npos) << r.err;
  EXPECT_EQ(ReadAll(dir_ + "/out/a.csv"), "previous run\n");
  EXPECT_EQ(EntriesOf(dir_ + "/out"), std::vector<std::string>{"a.csv"});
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

// A directory where a rule file belongs is an error at the .include (it used
// to read as an empty file), and as the program itself.
TEST_F(RulesCliTest, ADirectoryIsNoRuleFile) {
  std::filesystem::create_directories(dir_ + "/sub");
  WriteFile(dir_ + "/inc.dl", ".decl a(x: number)\n.include \"sub\"\na(1).\n");
  for (bool run : {false, true}) {
    auto r = run ? RunSemloc({"rules", "run", dir_ + "/inc.dl", "-D", dir_})
                 : RunSemloc({"rules", "check", dir_ + "/inc.dl"});
    EXPECT_EQ(r.exit_code, 2) << run << r.err;
    EXPECT_NE(r.err.find("inc.dl:2:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is a directory, not a rule file"), std::string::npos) << r.err;
  }
  auto top = RunSemloc({"rules", "check", dir_ + "/sub"});
  EXPECT_EQ(top.exit_code, 2) << top.err;
  EXPECT_NE(top.err.find("is a directory"), std::string::npos) << top.err;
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

std::string Repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

// Expressions deeper than the parser's limit (rules/parser.h) are an error
// at the operator too many, in every command that reads rules; at the limit
// every later pass (evaluation, formatting, lint) still works.
TEST_F(RulesCliTest, TooDeepExpressionIsAnErrorInEveryCommand) {
  const std::string head = ".decl p(a: number)\n.output p\np(X) :- X = 1";
  WriteFile(dir_ + "/deep.dl", head + Repeat(" + 1", 255) + ".\n");
  WriteFile(dir_ + "/chain.dl", head + Repeat(" + 1", 20000) + ".\n");
  // "p(X) :- X = 1" is 13 columns; the 256th '+' is at 15 + 4 * 255.
  const std::string error =
      dir_ + "/chain.dl:3:1035: error: expression nested too deeply (more than 256 levels)";
  for (std::string command : {"check", "run", "lint", "fmt"}) {
    std::vector<std::string> args = {"rules", command, dir_ + "/chain.dl"};
    if (command == "run") args.insert(args.end(), {"-D", "-"});
    auto r = RunSemloc(args);
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find(error), std::string::npos) << command << ": " << r.err;
  }
  auto run = RunSemloc({"rules", "run", dir_ + "/deep.dl", "-D", "-"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("\n256\n"), std::string::npos) << run.out;
  // fmt wraps the long line (exit 1 with the diff): its round trip through
  // the parser and ToString holds at the limit.
  auto fmt = RunSemloc({"rules", "fmt", "--check", dir_ + "/deep.dl"});
  EXPECT_EQ(fmt.exit_code, 1) << fmt.err;
  EXPECT_NE(fmt.out.find("+++ b/"), std::string::npos) << fmt.out;
  auto lint = RunSemloc({"rules", "lint", dir_ + "/deep.dl"});
  EXPECT_EQ(lint.exit_code, 0) << lint.err;
  EXPECT_NE(lint.out.find("0 warnings"), std::string::npos) << lint.out;
  // Nested parentheses and unary minus signs (the fuzzer's crashes).
  WriteFile(dir_ + "/parens.dl",
            head + " + " + Repeat("(", 10000) + "1" + Repeat(")", 10000) + ".\n");
  auto parens = RunSemloc({"rules", "check", dir_ + "/parens.dl"});
  EXPECT_EQ(parens.exit_code, 2);
  EXPECT_NE(parens.err.find(dir_ + "/parens.dl:3:272: error: expression nested too deeply"),
            std::string::npos)
      << parens.err;
  WriteFile(dir_ + "/minus.dl", head + " + " + Repeat("-", 100000) + "X.\n");
  auto minus = RunSemloc({"rules", "check", dir_ + "/minus.dl"});
  EXPECT_EQ(minus.exit_code, 2);
  EXPECT_NE(minus.err.find(dir_ + "/minus.dl:3:272: error: expression nested too deeply"),
            std::string::npos)
      << minus.err;
  auto query = RunSemloc({"query", "--program", dir_ + "/tc.dl", "-F", dir_ + "/facts",
                          "path(1, Y), Y = 1" + Repeat(" + 1", 300)});
  EXPECT_EQ(query.exit_code, 2);
  EXPECT_NE(query.err.find("<query>:1:1039: error: expression nested too deeply"),
            std::string::npos)
      << query.err;
}

// A proof as deep as the data: --depth is capped (ProofPrinter::kMaxDepth)
// with a note where the proof is cut, so output and time stay small.
TEST_F(RulesCliTest, ExplainCapsTheDepthOfLongProofs) {
  WriteFile(dir_ + "/reach.dl",
            ".decl edge(a: number, b: number)\n.input edge\n.decl reach(a: number)\n"
            ".output reach\nreach(0).\nreach(Y) :- reach(X), edge(X, Y).\n");
  std::string chain;
  for (int i = 0; i < 5000; ++i) chain += std::to_string(i) + "\t" + std::to_string(i + 1) + "\n";
  WriteFile(dir_ + "/chain/edge.facts", chain);
  auto text = RunSemloc({"rules", "explain", dir_ + "/reach.dl", "-F", dir_ + "/chain", "--depth",
                         "100000", "reach(5000)"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_LT(text.out.size(), 1u << 20);
  // 256 levels: reach(5000) down to reach(4745), whose premises are cut.
  EXPECT_EQ(text.out.find("reach(5000)  [rule "), 0u) << text.out.substr(0, 200);
  std::string deepest = Repeat("  ", 255) + "reach(4745)  [rule ";
  EXPECT_NE(text.out.find("\n" + deepest), std::string::npos);
  EXPECT_EQ(text.out.find("reach(4744)"), std::string::npos);
  EXPECT_NE(
      text.out.find(Repeat("  ", 256) + "... (proof cut at 256 levels, the most a proof prints)\n"),
      std::string::npos);
  // An ordinary --depth cuts as before, without the note.
  auto shallow = RunSemloc({"rules", "explain", dir_ + "/reach.dl", "-F", dir_ + "/chain",
                            "--depth", "2", "reach(5000)"});
  ASSERT_EQ(shallow.exit_code, 0) << shallow.err;
  EXPECT_NE(shallow.out.find("\n    ...\n"), std::string::npos) << shallow.out;
  EXPECT_EQ(shallow.out.find("proof cut"), std::string::npos) << shallow.out;

  auto json = RunSemloc({"rules", "explain", dir_ + "/reach.dl", "-F", dir_ + "/chain", "--depth",
                         "100000", "--format", "json", "reach(5000)"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_LT(json.out.size(), 4u << 20);
  nlohmann::json node = nlohmann::json::parse(json.out).at(0);
  int levels = 1;
  while (!node["premises"].empty()) {
    node = node["premises"][0];
    ++levels;
  }
  EXPECT_EQ(levels, 256);
  EXPECT_EQ(node["tuple"], "reach(4745)");
  EXPECT_EQ(node["truncated"], true);
  EXPECT_EQ(node["note"], "proof cut at 256 levels, the most a proof prints");
}

// plausibility.dl's disjunctive rules use every variable twice; `rules
// check` counts singletons as `rules lint` does (per rule as written).
TEST_F(RulesCliTest, CheckGivesNoFalseSingletonWarningsForDisjunctions) {
  auto r = RunSemloc({"rules", "check", semloc::testing::SourcePath("rules/plausibility.dl")});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("occurs only once"), std::string::npos) << r.err;
  WriteFile(dir_ + "/or.dl",
            ".decl q(a: number, b: number)\n.input q\n.decl p(a: number)\n.output p\n"
            "p(A) :- q(A, B), (B = 1 ; q(B, C), C > A ; q(B, D)).\n");
  auto check = RunSemloc({"rules", "check", dir_ + "/or.dl"});
  EXPECT_EQ(check.exit_code, 0) << check.err;
  const std::string warning = dir_ + "/or.dl:5:49: warning: variable 'D' occurs only once";
  EXPECT_NE(check.err.find(warning), std::string::npos) << check.err;
  EXPECT_EQ(check.err.find("occurs only once", check.err.find(warning) + warning.size()),
            std::string::npos)
      << check.err;
  auto lint = RunSemloc({"rules", "lint", dir_ + "/or.dl"});
  EXPECT_NE(lint.out.find(warning), std::string::npos) << lint.out;
  EXPECT_NE(lint.out.find("1 warning in 1 file"), std::string::npos) << lint.out;
}

TEST_F(RulesCliTest, QueryArityErrorPointsAtTheDeclaration) {
  auto r =
      RunSemloc({"query", "--program", dir_ + "/tc.dl", "-F", dir_ + "/facts", "path(1, 2, Y)"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("arity mismatch: relation 'path' has 2 attributes but is used here with 3"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("help: match its declaration at " + dir_ + "/tc.dl:3:7\n"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace semloc::rules

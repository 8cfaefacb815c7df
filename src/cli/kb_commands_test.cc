// End-to-end checks of `semloc kb init | load | dump`, run as a user would.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/process.h"

namespace semloc::cli {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::WriteFile;

class KbCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc-kb-cli");
    kb_ = dir_ + "/kb.sqlite";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  void Init() {
    auto r = RunSemloc({"kb", "init", "--kb", kb_});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  std::string dir_;
  std::string kb_;
};

TEST_F(KbCommandsTest, InitLoadDumpRoundTrip) {
  auto r = RunSemloc({"kb", "init", "--kb", kb_});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("schema version 1"), std::string::npos) << r.out;
  WriteFile(dir_ + "/facts.jsonl",
            "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n"
            "{\"relation\": \"near\", \"args\": [\"o3\", \"robot\"]}\n"
            "{\"relation\": \"height\", \"args\": [\"o2\", 1.25]}\n");
  WriteFile(dir_ + "/facts/class.facts", "o2\tdoorplate_a\no3\tfire_plug\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/facts.jsonl", dir_ + "/facts"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 file(s) into " + kb_ + ": 5 new tuple(s), 0 duplicate(s)"),
            std::string::npos)
      << r.out;
  // Loading again: everything is a duplicate, nothing changes.
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/facts.jsonl", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto report = nlohmann::json::parse(r.out);
  ASSERT_EQ(report.size(), 2u);
  EXPECT_EQ(report[0]["relation"], "near");
  EXPECT_EQ(report[0]["new"], 0);
  EXPECT_EQ(report[0]["duplicate"], 2);

  r = RunSemloc({"kb", "dump", "--kb", kb_, "near", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "a0,a1\no2,robot\no3,robot\n");
  r = RunSemloc({"kb", "dump", "--kb", kb_, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto all = nlohmann::json::parse(r.out);
  EXPECT_EQ(all["height"][0]["a1"], 1.25);
  EXPECT_EQ(all["class"][1]["a1"], "fire_plug");
  EXPECT_EQ(all["near"].size(), 2u);
  r = RunSemloc({"kb", "dump", "--kb", kb_});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("near(a0: symbol, a1: symbol): 2 tuple(s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("doorplate_a"), std::string::npos) << r.out;
}

TEST_F(KbCommandsTest, LoadsTheOntologyFromTurtle) {
  Init();
  auto r = RunSemloc({"kb", "load", "--kb", kb_, semloc::testing::SourcePath("ontology/semloc.ttl"),
                      "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto report = nlohmann::json::parse(r.out);
  ASSERT_FALSE(report.empty());
  EXPECT_EQ(report[0]["relation"], "triple");
  EXPECT_GT(report[0]["new"].get<int>(), 50);
  r = RunSemloc({"kb", "dump", "--kb", kb_, "triple", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("rdfs:subClassOf"), std::string::npos);

  // A Turtle syntax error loads nothing, names file:line:col and exits 2.
  WriteFile(dir_ + "/bad.ttl", "@prefix ex: <http://example.org/> .\nex:a ex:b .\n");
  WriteFile(dir_ + "/ok.jsonl", "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/ok.jsonl", dir_ + "/bad.ttl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.ttl:2:"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "dump", "--kb", kb_, "near"});
  EXPECT_EQ(r.exit_code, 2) << "the good file must not have been loaded either";
}

TEST_F(KbCommandsTest, InitRefusesToOverwriteUnlessForced) {
  Init();
  auto r = RunSemloc({"kb", "init", "--kb", kb_});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "init", "--kb", kb_, "--force"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(KbCommandsTest, BadLineLoadsNothingAndNamesFileAndLine) {
  Init();
  const std::string facts = dir_ + "/f.jsonl";
  WriteFile(facts,
            "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n"
            "{\"relation\": \"near\", \"args\": [\"o3\", 7]}\n");
  auto r = RunSemloc({"kb", "load", "--kb", kb_, facts});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(facts + ":2: "), std::string::npos) << r.err;
  r = RunSemloc({"kb", "dump", "--kb", kb_, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out), nlohmann::json::object());  // nothing was loaded

  WriteFile(dir_ + "/edge.facts", "1\t2\n2\tthree\t4\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/edge.facts"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir_ + "/edge.facts:2: "), std::string::npos) << r.err;

  WriteFile(dir_ + "/broken.jsonl", "{\"relation\": \"near\", \"args\": [\"o2\",]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/broken.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir_ + "/broken.jsonl:1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("invalid JSON"), std::string::npos) << r.err;
}

TEST_F(KbCommandsTest, TypeClashWithStoredDeclarationIsRefused) {
  Init();
  WriteFile(dir_ + "/a.jsonl", "{\"relation\": \"height\", \"args\": [\"o2\", 1.5]}\n");
  WriteFile(dir_ + "/b.jsonl", "{\"relation\": \"height\", \"args\": [\"o3\", \"tall\"]}\n");
  ASSERT_EQ(RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/a.jsonl"}).exit_code, 0);
  auto r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/b.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir_ + "/b.jsonl:1: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expects a float"), std::string::npos) << r.err;
  // Wrong arity against the stored declaration.
  WriteFile(dir_ + "/c.jsonl", "{\"relation\": \"height\", \"args\": [\"o3\"]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/c.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("arity 2, found 1"), std::string::npos) << r.err;
}

TEST_F(KbCommandsTest, UnknownRelationSuggestsTheClosest) {
  Init();
  WriteFile(dir_ + "/a.jsonl", "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n");
  ASSERT_EQ(RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/a.jsonl"}).exit_code, 0);
  auto r = RunSemloc({"kb", "dump", "--kb", kb_, "naer"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown relation 'naer'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'near'?"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "dump", "--kb", kb_, "--format", "csv"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("name the RELATION"), std::string::npos) << r.err;
}

TEST_F(KbCommandsTest, MissingForeignAndNewerFilesAreRefused) {
  auto r = RunSemloc({"kb", "dump", "--kb", dir_ + "/missing.sqlite"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no such knowledge base"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "load", "--kb", dir_ + "/missing.sqlite", dir_ + "/x.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  WriteFile(dir_ + "/notes.txt", "just text, not SQLite, but long enough to have a header\n");
  r = RunSemloc({"kb", "dump", "--kb", dir_ + "/notes.txt"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not an SQLite database"), std::string::npos) << r.err;
  Init();
  WriteFile(dir_ + "/a.jsonl", "{\"relation\": \"p\", \"args\": [1]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/a.jsonl", dir_ + "/missing.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.jsonl: no such file"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "load", "--kb", kb_});
  EXPECT_EQ(r.exit_code, 2);  // no inputs: usage error

  // A file from a future semloc.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(kb_.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE meta SET value = '2' WHERE key = 'schema_version'", nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  r = RunSemloc({"kb", "dump", "--kb", kb_});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("was written by semloc schema version 2; this semloc reads up to 1; "
                       "upgrade semloc"),
            std::string::npos)
      << r.err;
}

TEST_F(KbCommandsTest, HelpDescribesEachCommand) {
  for (const char* command : {"init", "load", "dump"}) {
    auto r = RunSemloc({"kb", command, "--help"});
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_NE(r.out.find("--kb"), std::string::npos) << command;
  }
}

}  // namespace
}  // namespace semloc::cli

// End-to-end checks of the command line's common behaviour.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/text.h"
#include "support/process.h"

namespace semloc::cli {
namespace {

using semloc::testing::RunSemloc;

TEST(Cli, VersionPrintsAndExitsZero) {
  auto r = RunSemloc({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("semloc "), std::string::npos);
}

TEST(Cli, HelpListsSubcommands) {
  auto r = RunSemloc({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Usage:"), std::string::npos);
}

TEST(Cli, UnknownSubcommandIsUsageError) {
  auto r = RunSemloc({"no-such-command"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(r.err.empty());
}

TEST(Cli, NoSubcommandIsUsageError) {
  auto r = RunSemloc({});
  EXPECT_EQ(r.exit_code, 2);
}

// Floating-point options reject "nan" by name (cli/validators.h): CLI11's own
// range checks let it through, and before these validators `sim
// --p-detect-near nan` ran with the map's value and `sim scene --filter-noise
// nan` ran with a NaN motion model.
TEST(Cli, NanIsRejectedByOptionName) {
  const std::string map = semloc::testing::SourcePath("data/maps/paper_corridor.json");
  const std::vector<std::vector<std::string>> commands = {
      {"sim", "--map", map, "--trials", "1", "--p-detect-near", "nan"},
      {"sim", "--map", map, "--trials", "1", "--plan-bin-xy", "nan"},
      {"sim", "scene", "--map", map, "--filter-noise", "nan"},
      {"plan", "--map", map, "--belief", "b.json", "--bin-xy", "nan"},
      {"plan", "--map", map, "--belief", "b.json", "--odometry-noise", "inf"},
      {"rules", "run", "x.dl", "--timeout", "nan"},
      {"rules", "test", "x.test", "--threshold", "nan"},
      {"query", "--kb", "kb.sqlite", "q(X)", "--timeout", "nan"},
      {"serve", "--query-timeout", "nan"},
      {"localize", "--map", map, "--images", "folder", "--period", "nan"},
      {"detect", "--models", "models", "img.png", "--period", "-1"}};
  for (const std::vector<std::string>& args : commands) {
    auto r = RunSemloc(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << args[args.size() - 2];
    EXPECT_NE(r.err.find(args[args.size() - 2] + ": must be a finite number"), std::string::npos)
        << r.err;
  }
}

// Seeds are whole numbers >= 0 in every command that takes one: CLI11 reads
// an unsigned option with strtoull, which took "-1" as 2^64 - 1 and ran.
TEST(Cli, NegativeSeedsAreRefusedByEveryCommand) {
  const std::string map = semloc::testing::SourcePath("data/maps/paper_corridor.json");
  const std::vector<std::vector<std::string>> commands = {
      {"sim", "--map", map, "--trials", "1", "--seed"},
      {"sim", "scene", "--map", map, "--seed"},
      {"sim", "calibrate", "--map", map, "--seed"},
      {"localize", "--map", map, "--log", "x.jsonl", "--out", "x.json", "--seed"},
      {"demo", "--seed"},
      {"serve", "--kb", "kb.sqlite", "--map", map, "--seed"},
      {"detect", "--models", "models", "img.png", "--seed"}};
  for (std::vector<std::string> args : commands)
    for (const char* bad : {"-1", "-0", "1e3", "0x10"}) {
      args.push_back(bad);
      auto r = RunSemloc(args);
      EXPECT_EQ(r.exit_code, 2) << args[0] << " --seed " << bad;
      EXPECT_NE(r.err.find(std::string("--seed: must be a whole number >= 0 (got '") + bad + "')"),
                std::string::npos)
          << r.err;
      args.pop_back();
    }
}

// Thread counts and sizes are whole numbers >= 1 (cli/validators.h
// AtLeastOne; serve's --threads >= 2, --max-body >= 16): -1 threads used to mean "every core" or a
// pool of 2^64 - 1.
TEST(Cli, CountsBelowOneAreRefusedByName) {
  const std::string map = semloc::testing::SourcePath("data/maps/paper_corridor.json");
  const std::vector<std::vector<std::string>> commands = {
      {"sim", "--map", map, "--trials", "1", "--threads"},
      {"localize", "--manifest", "m.json", "--threads"},
      {"localize", "--map", map, "--log", "x.jsonl", "--out", "x.json", "--min-particles"},
      {"localize", "--map", map, "--log", "x.jsonl", "--out", "x.json", "--max-particles"},
      {"serve", "--kb", "kb.sqlite", "--map", map, "--threads"},
      {"serve", "--kb", "kb.sqlite", "--map", map, "--max-body"},
      {"serve", "--kb", "kb.sqlite", "--map", map, "--max-tuples"}};
  for (std::vector<std::string> args : commands)
    for (const char* bad : {"-1", "0"}) {
      const std::string option = args.back();
      args.push_back(bad);
      auto r = RunSemloc(args);
      EXPECT_EQ(r.exit_code, 2) << args[0] << " " << option << " " << bad;
      // serve's worker pool and body limit have the server's own minimums.
      const std::string least = args[0] == "serve" && option == "--threads"    ? "2"
                                : args[0] == "serve" && option == "--max-body" ? "16"
                                                                               : "1";
      EXPECT_NE(
          r.err.find(option + ": must be a whole number >= " + least + " (got '" + bad + "')"),
          std::string::npos)
          << r.err;
      args.pop_back();
    }
}

// Every command takes its map through LoadCheckedMap (contextmap/checked_map.h): a
// class the ontology lacks, which `semloc map check` always refused, is
// refused by all of them before the work, naming the file and JSON path.
TEST(Cli, AMapClassOutsideTheOntologyIsRefusedByEveryCommand) {
  const std::string dir = semloc::testing::MakeTempDir("semloc-unicorn");
  nlohmann::json doc =
      nlohmann::json::parse(ReadFile(semloc::testing::SourcePath("data/maps/paper_corridor.json")));
  doc["landmarks"][2]["class"] = "unicorn";
  const std::string map = dir + "/unicorn.json";
  semloc::testing::WriteFile(map, doc.dump(2));
  const std::vector<std::vector<std::string>> commands = {
      {"map", "check", map},
      {"filter", "--map", map, "--log", "x.jsonl", "--out", dir + "/f.jsonl"},
      {"localize", "--map", map, "--log", "x.jsonl", "--out", dir + "/o.json"},
      {"localize", "--map", map, "--log", "x.jsonl", "--out", dir + "/o.json", "--no-filter"},
      {"context", "--map", map, "--log", "x.jsonl"},
      {"calibrate", "--map", map, "--log", "x.jsonl"},
      {"plan", "--map", map, "--belief", "b.json"},
      {"query", "--map", map, "sees(n3, H, L, D, B)"},
      {"sim", "--map", map, "--trials", "1", "--max-steps", "1"},
      {"sim", "--map", map, "--steps", "1", "--out", dir + "/s.jsonl"},
      {"sim", "scene", "--map", map},
      {"sim", "calibrate", "--map", map},
      {"import", "mrclam", "--dataset", dir, "--robot", "1", "--map", map, "--out",
       dir + "/i.jsonl"},
      {"serve", "--kb", dir + "/kb.sqlite", "--map", map, "--allow-unauthenticated", "--listen",
       "127.0.0.1:0"}};
  for (const std::vector<std::string>& args : commands) {
    auto r = RunSemloc(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << args[1];
    EXPECT_NE(r.err.find(map + ": $.landmarks[2].class: class 'unicorn' is not in the ontology"),
              std::string::npos)
        << args[0] << " " << args[1] << ": " << r.err;
  }
  for (const char* name : {"f.jsonl", "o.json", "s.jsonl", "i.jsonl", "kb.sqlite"})
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + name)) << name;
  // A class of the ontology that is no landmark, as map check says.
  doc["landmarks"][2]["class"] = "wall";
  semloc::testing::WriteFile(map, doc.dump(2));
  auto r = RunSemloc({"query", "--map", map, "sees(n3, H, L, D, B)"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(map + ": $.landmarks[2].class: class 'wall' is no kind of landmark in the "
                             "ontology"),
            std::string::npos)
      << r.err;
  std::filesystem::remove_all(dir);
}

// The bundled maps pass the same check in every command (their
// capitalised ids, L6..L20, are symbols like any: quoted in rules).
TEST(Cli, TheBundledMapsPassTheOntologyCheck) {
  for (const char* name :
       {"data/maps/paper_corridor.json", "data/maps/mrclam.json", "data/maps/mrclam_semantic.json",
        "data/vision/sequence/corridor.json"}) {
    auto r = RunSemloc({"map", "check", semloc::testing::SourcePath(name)});
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
  }
  auto r = RunSemloc({"query", "--map", semloc::testing::SourcePath("data/maps/mrclam.json"),
                      "landmark(\"L6\", C, _, _, _)", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("tube_6"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace semloc::cli

namespace semloc::cli {
namespace {

TEST(Demo, RunsTheStagesAndWritesBeliefPictures) {
  std::string dir = semloc::testing::MakeTempDir("semloc-demo");
  auto r = RunSemloc({"demo", "--out-dir", dir, "--particles", "300"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Contextual map of paper_corridor"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("contextual  true"), std::string::npos) << r.out;
  for (const char* name : {"/belief_contextual_start.png", "/belief_contextual_end.png",
                           "/belief_metric_start.png", "/belief_metric_end.png"})
    EXPECT_TRUE(std::filesystem::exists(dir + name)) << name;
  std::filesystem::remove_all(dir);
}

// An --out-dir that cannot be created fails at once with exit 2 (it used to
// run the whole demo and end with an internal error).
TEST(Demo, AnOutDirThatCannotBeCreatedIsAnInputErrorBeforeTheWork) {
  std::string dir = semloc::testing::MakeTempDir("semloc-demo-bad");
  semloc::testing::WriteFile(dir + "/file", "x");
  auto r = RunSemloc({"demo", "--out-dir", dir + "/file/pictures"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot create the --out-dir folder"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("Contextual map"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

TEST(Query, AnswersFromTheContextualMapOfAMap) {
  auto r =
      RunSemloc({"query", "--map", semloc::testing::SourcePath("data/maps/paper_corridor.json"),
                 "sees(n3, H, L, D, B), landmark(L, fire_plug, _, _, _)", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The paper's fig 6: from n3, turning brings the fire plug fp1 into view.
  EXPECT_NE(r.out.find(",fp1,"), std::string::npos) << r.out;
  r = RunSemloc({"query", "--map", semloc::testing::SourcePath("data/maps/paper_corridor.json"),
                 "seez(n3, H, L, D, B)"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("did you mean 'sees'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace semloc::cli

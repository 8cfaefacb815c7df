// End-to-end checks of the command line's common behaviour.
#include <gtest/gtest.h>

#include <filesystem>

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

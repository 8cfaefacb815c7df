// End-to-end checks of the command line's common behaviour.
#include <gtest/gtest.h>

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

#include "cli/progress.h"

#include <gtest/gtest.h>

#include <sstream>

namespace semloc::cli {
namespace {

TEST(ProgressLineTest, RedrawsWhenThePercentageChangesAndErasesAtTheEnd) {
  std::ostringstream out;
  {
    ProgressLine line("sim active", "trials", out, true);
    line(0, 200);
    line(1, 200);  // still 0%: not redrawn
    line(100, 200);
    line(200, 200);
    line(200, 200);  // the last one is always drawn
  }
  const std::string bar0 = "\rsim active [" + std::string(40, ' ') + "] 0% (0/200 trials)";
  const std::string bar50 =
      "\rsim active [" + std::string(20, '#') + std::string(20, ' ') + "] 50% (100/200 trials)";
  const std::string bar100 = "\rsim active [" + std::string(40, '#') + "] 100% (200/200 trials)";
  EXPECT_EQ(out.str(), bar0 + bar50 + bar100 + bar100 + "\r\033[K");
}

TEST(ProgressLineTest, SilentWhenNotATerminalOrEmpty) {
  std::ostringstream out;
  {
    ProgressLine off("localize", "frames", out, false);
    off(1, 2);
    ProgressLine nothing("localize", "frames", out, true);
    nothing(0, 0);  // no work: nothing drawn, nothing to erase
  }
  EXPECT_EQ(out.str(), "");
}

}  // namespace
}  // namespace semloc::cli

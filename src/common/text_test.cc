#include "common/text.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace semloc {
namespace {

TEST(JoinStrings, SeparatesPartsOnly) {
  EXPECT_EQ(JoinStrings({}, "|"), "");
  EXPECT_EQ(JoinStrings({"a"}, "|"), "a");
  EXPECT_EQ(JoinStrings({"a", "", "c"}, ", "), "a, , c");
}

TEST(EditDistance, Classic) {
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(EditDistance("same", "same"), 0u);
}

TEST(DidYouMean, SuggestsCloseNamesOnly) {
  std::vector<std::string> names = {"near", "nearby", "far", "left_front"};
  EXPECT_EQ(DidYouMean("naer", names), " (did you mean 'near'?)");
  EXPECT_EQ(DidYouMean("left_frnt", names), " (did you mean 'left_front'?)");
  EXPECT_EQ(DidYouMean("completely_different", names), "");
}

TEST(ReadFile, MissingFileIsInputError) {
  try {
    ReadFile("/nonexistent/semloc/file");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/semloc/file"), std::string::npos);
  }
}

}  // namespace
}  // namespace semloc

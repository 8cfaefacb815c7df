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

TEST(FirstInvalidUtf8, FindsTheFirstByteThatIsNotUtf8) {
  constexpr size_t kNone = std::string_view::npos;
  EXPECT_EQ(FirstInvalidUtf8(""), kNone);
  EXPECT_EQ(FirstInvalidUtf8("plain ascii"), kNone);
  EXPECT_EQ(FirstInvalidUtf8("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"), kNone);  // é € 😀
  EXPECT_EQ(FirstInvalidUtf8("a\xFF"), 1u);
  EXPECT_EQ(FirstInvalidUtf8("ab\xC3"), 2u);            // cut off
  EXPECT_EQ(FirstInvalidUtf8("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(FirstInvalidUtf8("x\xE0\x80\xAF"), 1u);     // overlong
  EXPECT_EQ(FirstInvalidUtf8("\xED\xA0\x80"), 0u);      // a surrogate
  EXPECT_EQ(FirstInvalidUtf8("\xF4\x90\x80\x80"), 0u);  // beyond U+10FFFF
  EXPECT_EQ(FirstInvalidUtf8("\xC3\x28"), 0u);          // bad continuation
  EXPECT_EQ(FirstInvalidUtf8(std::string_view("a\0b", 3)), kNone);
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

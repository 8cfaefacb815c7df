#include "rules/text_constraint.h"

#include <gtest/gtest.h>

#include <string>

namespace semloc::rules {
namespace {

TEST(TextConstraintTest, MatchIsAWholeTextMatch) {
  TextPatterns patterns;
  EXPECT_TRUE(patterns.Matches(1, "door.*", "doorplate_a"));
  EXPECT_FALSE(patterns.Matches(2, "plate", "doorplate_a"));  // a part is not enough
  EXPECT_TRUE(patterns.Matches(3, ".*plate.*", "doorplate_a"));
  EXPECT_TRUE(patterns.Matches(4, "tube_[0-9]+", "tube_17"));
  EXPECT_FALSE(patterns.Matches(4, "tube_[0-9]+", "tube_x"));
  EXPECT_TRUE(patterns.Matches(5, "", ""));
}

TEST(TextConstraintTest, ABadPatternMatchesNothingAndIsReported) {
  TextPatterns patterns;
  EXPECT_FALSE(patterns.Matches(1, "(unclosed", "(unclosed"));
  ASSERT_TRUE(PatternError("(unclosed").has_value());
  EXPECT_NE(PatternError("(unclosed")->find("missing )"), std::string::npos)
      << *PatternError("(unclosed");
  EXPECT_FALSE(PatternError("a|b*").has_value());
}

TEST(TextConstraintTest, ThePatternOfAKeyIsCompiledOnceAndTheCacheIsBounded) {
  TextPatterns patterns;
  // The key names the pattern: a second text under the same key reuses it.
  EXPECT_TRUE(patterns.Matches(7, "a+", "aaa"));
  EXPECT_TRUE(patterns.Matches(7, "a+", "a"));
  for (uint64_t k = 0; k < 3 * TextPatterns::kMaxCached; ++k) {
    const std::string p = "x" + std::to_string(k);
    ASSERT_TRUE(patterns.Matches(100 + k, p, p)) << k;
  }
  EXPECT_TRUE(patterns.Matches(7, "a+", "aa"));  // recompiled after the cache started over
}

TEST(TextConstraintTest, MatchingALongTextNeitherRecursesNorBacktracks) {
  // libstdc++'s std::regex recurses per character and overflows the stack on
  // texts like this one; (a|aa)*b would take exponential time by backtracking.
  const std::string text(200000, 'a');
  TextPatterns patterns;
  EXPECT_TRUE(patterns.Matches(1, "(a|b)*", text));
  EXPECT_FALSE(patterns.Matches(2, "(a|aa)*b", text));
}

TEST(TextConstraintTest, PatternsReadBytesAndAHugePatternDoesNotCompile) {
  TextPatterns patterns;
  EXPECT_TRUE(patterns.Matches(1, "caf.", "caf\xe9"));       // not UTF-8: still text
  EXPECT_FALSE(patterns.Matches(1, "caf.", "caf\xc3\xa9"));  // two bytes
  EXPECT_TRUE(patterns.Matches(2, ".*", "caf\xe9"));
  std::string huge;  // some 200,000 instructions, past kMaxPatternBytes
  for (int i = 0; i < 200; ++i) huge += "[a-z]{1000}";
  ASSERT_TRUE(PatternError(huge).has_value());
  EXPECT_NE(PatternError(huge)->find("too large"), std::string::npos) << *PatternError(huge);
  EXPECT_FALSE(patterns.Matches(3, huge, std::string(200000, 'a')));
}

TEST(TextConstraintTest, ContainsFindsAPart) {
  EXPECT_TRUE(TextContains("plate", "doorplate_a"));
  EXPECT_TRUE(TextContains("", "x"));
  EXPECT_FALSE(TextContains("fire", "doorplate_a"));
  EXPECT_FALSE(TextContains("doorplate_ab", "doorplate_a"));
}

}  // namespace
}  // namespace semloc::rules

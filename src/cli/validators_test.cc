#include "cli/validators.h"

#include <gtest/gtest.h>

#include <string>

namespace semloc::cli {
namespace {

// The validator's verdict on `text`: empty when accepted.
std::string Verdict(const CLI::Validator& v, std::string text) { return v(text); }

TEST(ValidatorsTest, FiniteRangeAcceptsTheBoundsAndRejectsNanInfinityAndOutside) {
  CLI::Validator v = FiniteRange(0.0, 1.0);
  for (const char* ok : {"0", "1", "0.5", "1e-3"}) EXPECT_EQ(Verdict(v, ok), "") << ok;
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "-0.1", "1.0001", "x", "0.5x", ""})
    EXPECT_NE(Verdict(v, bad), "") << bad;
  EXPECT_NE(Verdict(v, "nan").find("[0, 1]"), std::string::npos) << Verdict(v, "nan");
}

TEST(ValidatorsTest, NonNegativeAndPositiveDifferAtZero) {
  EXPECT_EQ(Verdict(FiniteNonNegative(), "0"), "");
  EXPECT_NE(Verdict(FinitePositive(), "0"), "");
  EXPECT_EQ(Verdict(FinitePositive(), "1e300"), "");
  for (const char* bad : {"nan", "inf", "-1"}) {
    EXPECT_NE(Verdict(FiniteNonNegative(), bad), "") << bad;
    EXPECT_NE(Verdict(FinitePositive(), bad), "") << bad;
  }
}

TEST(ValidatorsTest, PositiveAtMostExcludesZeroAndIncludesTheMaximum) {
  CLI::Validator v = FinitePositiveAtMost(1.0);
  for (const char* ok : {"1", "0.5", "1e-9"}) EXPECT_EQ(Verdict(v, ok), "") << ok;
  for (const char* bad : {"0", "-0", "1.0001", "nan", "inf", "-0.5"})
    EXPECT_NE(Verdict(v, bad), "") << bad;
  EXPECT_NE(Verdict(v, "0").find("(0, 1]"), std::string::npos) << Verdict(v, "0");
}

TEST(ValidatorsTest, AtLeastOneTakesWholeNumbersFromOne) {
  CLI::Validator v = AtLeastOne();
  for (const char* ok : {"1", "7", "1000000"}) EXPECT_EQ(Verdict(v, ok), "") << ok;
  for (const char* bad : {"0", "-1", "1.5", "x", "", "3x", "nan"})
    EXPECT_NE(Verdict(v, bad), "") << bad;
  // The message says what is needed, not CLI11's range up to DBL_MAX.
  EXPECT_EQ(Verdict(v, "0"), "must be a whole number >= 1 (got '0')");
  EXPECT_EQ(Verdict(v, "99999999999999999999"), "is too large (got '99999999999999999999')");
}

// Through CLI11: a rejected value is a parse error naming the option.
TEST(ValidatorsTest, ARejectedValueIsAParseErrorNamingTheOption) {
  CLI::App app;
  double x = 0.25;
  app.add_option("--rate", x)->check(FiniteRange(0.0, 1.0));
  try {
    app.parse(std::vector<std::string>{"nan", "--rate"});
    FAIL() << "nan accepted";
  } catch (const CLI::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("--rate"), std::string::npos) << e.what();
  }
  EXPECT_EQ(x, 0.25);
  app.parse(std::vector<std::string>{"0.75", "--rate"});  // CLI11 takes the vector reversed
  EXPECT_EQ(x, 0.75);
}

}  // namespace
}  // namespace semloc::cli

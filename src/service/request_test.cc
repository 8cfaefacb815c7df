#include "service/request.h"

#include <gtest/gtest.h>

#include <string>

namespace semloc::service {
namespace {

using nlohmann::json;

// The RequestError a call throws (fails the test when it throws none).
template <typename F>
RequestError ErrorOf(F f) {
  try {
    f();
  } catch (const RequestError& e) {
    return e;
  }
  ADD_FAILURE() << "no RequestError";
  return RequestError(0, "", "");
}

TEST(ParseJsonBody, ParsesAndKeepsTypes) {
  json j = ParseJsonBody(R"j({"a": [1, -2, 2.5, "x", null, true], "b": {"c": {}}})j");
  EXPECT_EQ(j["a"][0].get<int64_t>(), 1);
  EXPECT_TRUE(j["a"][1].is_number_integer());
  EXPECT_DOUBLE_EQ(j["a"][2].get<double>(), 2.5);
  EXPECT_EQ(j["a"][3], "x");
  EXPECT_TRUE(j["b"]["c"].is_object());
}

TEST(ParseJsonBody, SyntaxErrorsCarryTheLine) {
  RequestError e = ErrorOf([] { ParseJsonBody("{\n  \"a\": 1,\n  \"b\": \n}"); });
  EXPECT_EQ(e.status(), 400);
  EXPECT_EQ(e.code(), "bad_json");
  ASSERT_TRUE(e.line().has_value());
  EXPECT_EQ(*e.line(), 4);
  EXPECT_EQ(ErrorOf([] { ParseJsonBody("{\"a\": NaN}"); }).code(), "bad_json");
  EXPECT_EQ(ErrorOf([] { ParseJsonBody("{\"a\": 1"); }).code(), "bad_json");
  EXPECT_EQ(ErrorOf([] { ParseJsonBody("   "); }).code(), "bad_json");
}

TEST(ParseJsonBody, RefusesInvalidUtf8) {
  RequestError e = ErrorOf([] { ParseJsonBody("{\"q\": \"\xff\xfe\"}"); });
  EXPECT_EQ(e.code(), "bad_json");
}

TEST(ParseJsonBody, RefusesNumbersOutOfRangeWithTheirPath) {
  RequestError big = ErrorOf([] { ParseJsonBody(R"j({"facts": [{"args": [1, 1e999]}]})j"); });
  EXPECT_EQ(big.path(), "facts[0].args[1]");
  RequestError wide = ErrorOf([] { ParseJsonBody(R"j({"x": 123456789012345678901234567890})j"); });
  EXPECT_EQ(wide.path(), "x");
  RequestError unsigned_wide = ErrorOf([] { ParseJsonBody(R"j([18446744073709551615])j"); });
  EXPECT_EQ(unsigned_wide.path(), "[0]");
  EXPECT_NO_THROW(ParseJsonBody(R"j([9223372036854775807, -9223372036854775808, 1e300])j"));
}

TEST(ParseJsonBody, RefusesDuplicateKeysAndDeepNesting) {
  RequestError dup = ErrorOf([] { ParseJsonBody(R"j({"a": {"b": 1, "b": 2}})j"); });
  EXPECT_EQ(dup.path(), "a.b");
  std::string deep = std::string(100, '[') + std::string(100, ']');
  RequestError nested = ErrorOf([&] { ParseJsonBody(deep, 32); });
  EXPECT_NE(std::string(nested.what()).find("deeper than 32"), std::string::npos);
  std::string ok = std::string(31, '[') + std::string(31, ']');
  EXPECT_NO_THROW(ParseJsonBody(ok, 32));
  // A million brackets neither overflow the stack nor take long.
  std::string huge(1'000'000, '[');
  EXPECT_EQ(ErrorOf([&] { ParseJsonBody(huge, 32); }).code(), "bad_json");
}

TEST(IsValidUtf8, AcceptsWellFormedOnly) {
  EXPECT_TRUE(IsValidUtf8("plain"));
  EXPECT_TRUE(IsValidUtf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"));
  EXPECT_FALSE(IsValidUtf8("\xc3"));              // truncated
  EXPECT_FALSE(IsValidUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(IsValidUtf8("\xed\xa0\x80"));      // surrogate
  EXPECT_FALSE(IsValidUtf8("\xf4\x90\x80\x80"));  // beyond U+10FFFF
  EXPECT_FALSE(IsValidUtf8("\x80"));
}

TEST(FieldReader, TypesRangesAndUnknownFields) {
  json j = json::parse(R"j({"q": "x", "limit": 5, "lmit": 3, "n": 2.5})j");
  FieldReader r(j, "");
  EXPECT_EQ(r.RequiredString("q"), "x");
  EXPECT_EQ(r.Integer("limit", 1, 1, 10), 5);
  EXPECT_DOUBLE_EQ(r.Number("n", 0, 0, 3), 2.5);
  RequestError unknown = ErrorOf([&] { r.Finish(); });
  EXPECT_EQ(unknown.path(), "lmit");
  EXPECT_NE(std::string(unknown.what()).find("did you mean 'limit'"), std::string::npos);

  json k = json::parse(R"j({"pose": {"x": "1"}})j");
  FieldReader outer(k, "");
  FieldReader pose(outer.Required("pose"), "pose");
  RequestError wrong = ErrorOf([&] { pose.Number("x", 0, -1, 1); });
  EXPECT_EQ(wrong.path(), "pose.x");
  EXPECT_NE(std::string(wrong.what()).find("must be a number, got a string"), std::string::npos);
  RequestError missing = ErrorOf([&] { pose.Required("y"); });
  EXPECT_EQ(missing.path(), "pose.y");
  RequestError range = ErrorOf([&] {
    json l = json::parse(R"j({"limit": 0})j");
    FieldReader(l, "").Integer("limit", 1, 1, 10);
  });
  EXPECT_EQ(range.path(), "limit");
  EXPECT_EQ(ErrorOf([] { FieldReader(json::array(), "frame"); }).path(), "frame");
}

}  // namespace
}  // namespace semloc::service

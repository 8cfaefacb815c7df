#include "common/json_document.h"

#include <gtest/gtest.h>

#include <string>

#include "common/error.h"

namespace semloc {
namespace {

std::string ErrorOf(const std::string& text, int line = 0) {
  try {
    ParseJsonDocument(text, "f.json", "the help", line);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    return e.what();
  }
  return "accepted";
}

TEST(JsonDocument, ParsesAValidDocument) {
  nlohmann::json j = ParseJsonDocument("{\"a\": [1, 2.5, \"x\"], \"b\": {\"c\": null}}", "f.json");
  EXPECT_EQ(j["a"][1], 2.5);
  EXPECT_TRUE(j["b"]["c"].is_null());
}

// Every kind of bad JSON is an input error at file:line:col with the
// line, a caret and the help; never the JSON library's own exception.
TEST(JsonDocument, BadJsonIsAnInputErrorAtItsPlace) {
  EXPECT_EQ(ErrorOf("{\n  \"a\": ,\n}").rfind("f.json:2:8: error: invalid JSON: syntax error", 0),
            0u)
      << ErrorOf("{\n  \"a\": ,\n}");
  const std::string overflow = ErrorOf("{\"a\": [1,\n 1e400]}");
  EXPECT_EQ(overflow.rfind("f.json:2:6: error: invalid JSON: number overflow parsing '1e400'", 0),
            0u)
      << overflow;
  EXPECT_NE(overflow.find("^"), std::string::npos) << overflow;
  EXPECT_NE(overflow.find("help: the help"), std::string::npos) << overflow;
  EXPECT_EQ(ErrorOf("{\"a\": {\"b\": 1, \"b\": 2}}"),
            "f.json: $.a.b: key given twice in one object");
  EXPECT_EQ(ErrorOf("").rfind("f.json:1:1: error: invalid JSON", 0), 0u) << ErrorOf("");
}

// A JSON Lines line: the location names the file's line, no excerpt.
TEST(JsonDocument, OneLineOfAJsonLinesFileNamesItsLine) {
  const std::string e = ErrorOf("{\"t\": 1e999}", 7);
  EXPECT_EQ(e.rfind("f.json:7:11: error: invalid JSON: number overflow", 0), 0u) << e;
  EXPECT_EQ(e.find("^"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf("{\"a\": 1, \"a\": 1}", 3), "f.json:3: $.a: key given twice in one object");
}

// The one builder under ParseJsonDocument (files) and the service's request
// bodies: each failure with the path of the value, in the caller's style.
// Containers nested beyond kMaxDocumentDepth are an input error naming the
// path, reported at once: 100,000 levels overflowed the stack (a log line
// whose unknown field held them), and 1,000,000 unclosed '[' took a minute.
TEST(JsonDocument, NestingBeyondTheDocumentDepthIsAnInputError) {
  auto nested = [](int depth) {
    return std::string(static_cast<size_t>(depth), '[') +
           std::string(static_cast<size_t>(depth), ']');
  };
  EXPECT_NO_THROW(ParseJsonDocument(nested(kMaxDocumentDepth), "f.json"));
  std::string deep = ErrorOf(nested(kMaxDocumentDepth + 1), 7);
  EXPECT_EQ(deep.rfind("f.json:7: $[0][0]", 0), 0u) << deep.substr(0, 80);
  EXPECT_NE(deep.find("nested deeper than 256 levels"), std::string::npos) << deep;
  EXPECT_NE(ErrorOf("{\"x\": " + std::string(1000000, '[')).find("$.x[0][0]"), std::string::npos);
}

TEST(JsonDocument, ParseJsonValueNamesTheFailingValueByItsPath) {
  nlohmann::json out;
  auto failure = [&](const std::string& text, const JsonRules& rules) {
    std::optional<JsonFailure> f = ParseJsonValue(text, rules, out);
    EXPECT_TRUE(f.has_value()) << text;
    return f.value_or(JsonFailure{});
  };
  JsonRules file;
  JsonFailure dup = failure(R"({"a": [{"k": 1, "k": 2}]})", file);
  EXPECT_EQ(dup.kind, JsonFailure::Kind::kDuplicateKey);
  EXPECT_EQ(dup.path, "$.a[0].k");
  JsonRules request;
  request.root_path = "";
  request.max_depth = 3;
  request.integers_within_int64 = true;
  EXPECT_EQ(failure(R"({"a": [{"k": 1, "k": 2}]})", request).path, "a[0].k");
  JsonFailure deep = failure(R"({"a": [1, [[2]]]})", request);
  EXPECT_EQ(deep.kind, JsonFailure::Kind::kTooDeep);
  EXPECT_EQ(deep.path, "a[1][0]");
  EXPECT_EQ(deep.message, "nested deeper than 3 levels");
  JsonFailure big = failure(R"({"n": [0, 9223372036854775808]})", request);
  EXPECT_EQ(big.kind, JsonFailure::Kind::kNumberRange);
  EXPECT_EQ(big.path, "n[1]");
  EXPECT_EQ(failure("99999999999999999999", request).message,
            "integer out of range (beyond 64-bit signed): 99999999999999999999");
  JsonFailure syntax = failure("{\"a\": [1,\n 2,]}", request);
  EXPECT_EQ(syntax.kind, JsonFailure::Kind::kSyntax);
  EXPECT_EQ(syntax.path, "a[2]");
  EXPECT_GT(syntax.byte, 10u);
  // A syntax error names the value being read in the innermost open
  // container, not a key read in one already closed.
  EXPECT_EQ(failure(R"({"facts": [{"relation": "edge"}], })", request).path, "facts");
  EXPECT_EQ(failure(R"({"c": {,}})", request).path, "c");
  EXPECT_EQ(failure(R"({"a": {"b": [1, {"x": 1}]}, "a": 2})", file).path, "$.a");
  // A limit of 0 refuses every container.
  JsonRules flat = request;
  flat.max_depth = 0;
  EXPECT_EQ(failure("[]", flat).kind, JsonFailure::Kind::kTooDeep);
  EXPECT_FALSE(ParseJsonValue("7", flat, out));
  // Without the request's rules the same texts are values.
  EXPECT_FALSE(ParseJsonValue(R"({"a": [1, [[2]]]})", file, out));
  EXPECT_FALSE(ParseJsonValue("99999999999999999999", file, out));
  EXPECT_DOUBLE_EQ(out.get<double>(), 1e20);
  EXPECT_FALSE(ParseJsonValue(R"({"n": 9223372036854775808})", file, out));
  EXPECT_EQ(out["n"].get<uint64_t>(), 9223372036854775808u);
}

}  // namespace
}  // namespace semloc

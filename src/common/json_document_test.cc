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

}  // namespace
}  // namespace semloc

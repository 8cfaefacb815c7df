#include "common/json_lines.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace semloc {
namespace {

// A file of `text` in the test's own temporary directory.
std::string WriteTemp(const std::string& name, const std::string& text) {
  std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) /
                              ("semloc_json_lines_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string ErrorOf(const std::string& path) {
  try {
    JsonLinesReader reader(path, "test file", "record");
    nlohmann::json j;
    while (reader.Next(j)) {
    }
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    return e.what();
  }
  return "";
}

TEST(JsonLinesReader, SkipsBlankLinesAndCountsEveryLine) {
  std::string path = WriteTemp("ok.jsonl", "{\"a\": 1}\r\n\n  \t\n[2]\n");
  JsonLinesReader reader(path, "test file", "record");
  nlohmann::json j;
  ASSERT_TRUE(reader.Next(j));
  EXPECT_EQ(j["a"], 1);
  EXPECT_EQ(reader.line(), 1);
  ASSERT_TRUE(reader.Next(j));
  EXPECT_EQ(j[0], 2);
  EXPECT_EQ(reader.line(), 4);
  EXPECT_EQ(reader.where(), path + ":4");
  EXPECT_FALSE(reader.Next(j));
}

TEST(JsonLinesReader, BadLinesNameFileLineAndColumn) {
  std::string path = WriteTemp("bad.jsonl", "{}\n{\"a\": }\n");
  EXPECT_EQ(ErrorOf(path).rfind(path + ":2:7: error: invalid JSON: ", 0), 0u) << ErrorOf(path);
  // A number beyond double range and a key given twice are input errors at
  // their line too (ParseJsonDocument), never the JSON library's own exception.
  path = WriteTemp("huge.jsonl", "{\"a\": 1e999}\n");
  EXPECT_EQ(ErrorOf(path).rfind(path + ":1:11: error: invalid JSON: number overflow", 0), 0u)
      << ErrorOf(path);
  path = WriteTemp("twice.jsonl", "{}\n{\"a\": 1, \"a\": 2}\n");
  EXPECT_EQ(ErrorOf(path), path + ":2: $.a: key given twice in one object");
  EXPECT_EQ(ErrorOf("/nonexistent/x.jsonl"), "/nonexistent/x.jsonl: cannot open test file");
}

}  // namespace
}  // namespace semloc

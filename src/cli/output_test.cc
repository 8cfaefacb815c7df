#include "cli/output.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

namespace semloc::cli {
namespace {

Table Sample() {
  Table t;
  t.columns = {"X", "n", "f"};
  t.rows.push_back({std::string("o2"), int64_t{3}, 0.5});
  t.rows.push_back({std::string("a,\"b\""), int64_t{-1}, 1e-9});
  return t;
}

TEST(PrintTable, TableAlignsColumnsAndCountsRows) {
  std::ostringstream out;
  PrintTable(Sample(), OutputFormat::kTable, out);
  EXPECT_EQ(out.str(),
            "X      n   f\n"
            "o2     3   0.5\n"
            "a,\"b\"  -1  1e-09\n"
            "(2 rows)\n");
}

TEST(PrintTable, JsonKeepsTypes) {
  std::ostringstream out;
  PrintTable(Sample(), OutputFormat::kJson, out);
  auto j = nlohmann::json::parse(out.str());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["X"], "o2");
  EXPECT_EQ(j[0]["n"], 3);
  EXPECT_DOUBLE_EQ(j[0]["f"].get<double>(), 0.5);
}

TEST(PrintTable, CsvQuotes) {
  std::ostringstream out;
  PrintTable(Sample(), OutputFormat::kCsv, out);
  EXPECT_EQ(out.str(), "X,n,f\no2,3,0.5\n\"a,\"\"b\"\"\",-1,1e-09\n");
}

TEST(PrintTable, UnicodeWidthCountsCodePoints) {
  Table t;
  t.columns = {"name", "v"};
  t.rows.push_back({std::string("Türschild"), int64_t{1}});
  std::ostringstream out;
  PrintTable(t, OutputFormat::kTable, out);
  EXPECT_EQ(out.str(), "name       v\nTürschild  1\n(1 row)\n");
}

}  // namespace
}  // namespace semloc::cli

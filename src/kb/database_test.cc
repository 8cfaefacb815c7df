#include "kb/database.h"

#include <gtest/gtest.h>

#include <limits>

#include "common/error.h"

namespace semloc::kb {
namespace {

TEST(DatabaseTest, DeclareFindAndOrder) {
  Database db;
  Relation& near = db.Declare("near", {ColumnType::kSymbol, ColumnType::kSymbol}, {"a", "b"});
  db.Declare("height", {ColumnType::kSymbol, ColumnType::kFloat});
  EXPECT_EQ(&db.Declare("near", {ColumnType::kSymbol, ColumnType::kSymbol}), &near);
  EXPECT_EQ(db.Find("near"), &near);
  EXPECT_EQ(db.Find("nope"), nullptr);
  const Database& cdb = db;
  EXPECT_EQ(cdb.Find("near"), &near);
  EXPECT_EQ(db.RelationNames(), (std::vector<std::string>{"near", "height"}));
}

TEST(DatabaseTest, RedeclaringWithOtherTypesIsAnInputError) {
  Database db;
  db.Declare("near", {ColumnType::kSymbol, ColumnType::kSymbol});
  try {
    db.Declare("near", {ColumnType::kSymbol, ColumnType::kNumber});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("near(a0: symbol, a1: symbol)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(db.Declare("", {ColumnType::kSymbol}), Error);
}

TEST(DatabaseTest, DropKeepsOtherRelationsValid) {
  Database db;
  Relation& a = db.Declare("a", {ColumnType::kNumber});
  db.Declare("b", {ColumnType::kNumber});
  Relation& c = db.Declare("c", {ColumnType::kNumber});
  a.Insert(std::vector<Word>{1});
  db.Drop("b");
  db.Drop("missing");
  EXPECT_EQ(db.RelationNames(), (std::vector<std::string>{"a", "c"}));
  EXPECT_EQ(db.Find("b"), nullptr);
  EXPECT_TRUE(a.Contains(std::vector<Word>{1}));
  EXPECT_EQ(db.Find("c"), &c);
  db.Declare("b", {ColumnType::kFloat});
  EXPECT_EQ(db.RelationNames(), (std::vector<std::string>{"a", "c", "b"}));
}

TEST(DatabaseTest, FormatsEachType) {
  Database db;
  const uint32_t id = db.symbols().Intern("\xe5\xbb\x8a\xe4\xb8\x8b");
  EXPECT_EQ(db.Format(FromSymbol(id), ColumnType::kSymbol), "\xe5\xbb\x8a\xe4\xb8\x8b");
  EXPECT_EQ(db.Format(FromSymbol(99), ColumnType::kSymbol), "#99");
  EXPECT_EQ(db.Format(FromNumber(-42), ColumnType::kNumber), "-42");
  EXPECT_EQ(db.Format(FromNumber(std::numeric_limits<int64_t>::min()), ColumnType::kNumber),
            "-9223372036854775808");
  EXPECT_EQ(db.Format(FromFloat(0.1), ColumnType::kFloat), "0.1");
  EXPECT_EQ(db.Format(FromFloat(-0.0), ColumnType::kFloat), "-0");
  EXPECT_EQ(db.Format(FromFloat(1e300), ColumnType::kFloat), "1e+300");
  EXPECT_EQ(db.Format(FromFloat(2.0), ColumnType::kFloat), "2");
}

TEST(DatabaseTest, ColumnTypeNamesRoundTrip) {
  for (ColumnType t : {ColumnType::kSymbol, ColumnType::kNumber, ColumnType::kFloat}) {
    EXPECT_EQ(ParseColumnType(ColumnTypeName(t)), t);
  }
  EXPECT_FALSE(ParseColumnType("string").has_value());
}

}  // namespace
}  // namespace semloc::kb

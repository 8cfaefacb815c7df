#include "rules/query.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "rules/facts_io.h"
#include "rules/parser.h"

namespace semloc::rules {
namespace {

class QueryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ParseFacts("o1\trobot\no2\trobot\no3\tdoor\n", "near", db_.Declare("near", {S, S}, {"a", "b"}),
               db_.symbols());
    ParseFacts("o1\tdoorplate_a\no2\tfire_plug\no3\tdoorplate_a\n", "class",
               db_.Declare("class", {S, S}, {"obj", "cls"}), db_.symbols());
    ParseFacts("o1\t2\no2\t5\n", "dist", db_.Declare("dist", {S, kb::ColumnType::kNumber}),
               db_.symbols());
  }

  std::vector<std::string> Texts(const QueryResult& r) {
    std::vector<std::string> out;
    for (const auto& row : r.rows) {
      std::string line;
      for (size_t i = 0; i < row.size(); ++i) {
        if (i) line += ",";
        FormatCell(row[i], r.types[i], db_.symbols(), line);
      }
      out.push_back(line);
    }
    return out;
  }

  std::string ErrorOf(const std::string& query) {
    try {
      RunQuery(db_, query);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      return e.what();
    }
    ADD_FAILURE() << "no error for " << query;
    return "";
  }

  static constexpr kb::ColumnType S = kb::ColumnType::kSymbol;
  kb::Database db_;
};

TEST_F(QueryTest, ConjunctionWithConstantsGivesOneRowPerBinding) {
  QueryResult r = RunQuery(db_, "near(X, robot), class(X, doorplate_a)");
  EXPECT_EQ(r.columns, (std::vector<std::string>{"X"}));
  EXPECT_EQ(Texts(r), (std::vector<std::string>{"o1"}));
}

TEST_F(QueryTest, VariablesInFirstAppearanceOrderWildcardsHidden) {
  QueryResult r = RunQuery(db_, "class(O, C), near(O, _), dist(O, D), D > 1");
  EXPECT_EQ(r.columns, (std::vector<std::string>{"O", "C", "D"}));
  EXPECT_EQ(Texts(r), (std::vector<std::string>{"o1,doorplate_a,2", "o2,fire_plug,5"}));
}

TEST_F(QueryTest, AnyRuleBodyWithNegationDisjunctionAndAggregates) {
  EXPECT_EQ(Texts(RunQuery(db_, "class(X, _), !near(X, robot)")), (std::vector<std::string>{"o3"}));
  EXPECT_EQ(Texts(RunQuery(db_, "dist(X, 2) ; near(X, door)")),
            (std::vector<std::string>{"o1", "o3"}));
  EXPECT_EQ(Texts(RunQuery(db_, "N = count : { near(_, robot) }")),
            (std::vector<std::string>{"2"}));
  QueryResult yes = RunQuery(db_, "near(o1, robot)");
  EXPECT_TRUE(yes.columns.empty());
  EXPECT_EQ(yes.rows.size(), 1u);
  EXPECT_TRUE(RunQuery(db_, "near(o3, robot)").rows.empty());
  EXPECT_TRUE(RunQuery(db_, "near(X, nowhere)").rows.empty());
}

TEST_F(QueryTest, RangeGeneratesOrTestsAndItsVariableIsNoColumn) {
  QueryResult bound = RunQuery(db_, "dist(X, D), D = range(0, 3)");
  EXPECT_EQ(bound.columns, (std::vector<std::string>{"X", "D"}));
  EXPECT_EQ(Texts(bound), (std::vector<std::string>{"o1,2"}));
  QueryResult inline_call = RunQuery(db_, "dist(X, range(4, 7))");
  EXPECT_EQ(inline_call.columns, (std::vector<std::string>{"X"}));
  EXPECT_EQ(Texts(inline_call), (std::vector<std::string>{"o2"}));
}

TEST_F(QueryTest, QueryUsesProgramRules) {
  DiagnosticList d;
  Program rules = ParseProgramText(
      ".decl near(a: symbol, b: symbol)\n.decl close(a: symbol)\nclose(x) :- near(x, \"robot\").\n",
      "r.dl", d);
  ASSERT_FALSE(d.HasErrors());
  EXPECT_EQ(Texts(RunQuery(db_, "close(X), class(X, fire_plug)", &rules)),
            (std::vector<std::string>{"o2"}));
}

TEST_F(QueryTest, MalformedQueryNamesTheColumnWithACaret) {
  std::string m = ErrorOf("near(X, robot) class(X, y)");
  EXPECT_NE(m.find("<query>:1:16: error:"), std::string::npos) << m;
  EXPECT_NE(m.find(" 1 | near(X, robot) class(X, y)\n   |                ^"), std::string::npos)
      << m;
}

TEST_F(QueryTest, UnknownRelationAndWrongArityAreExplained) {
  std::string unknown = ErrorOf("naer(X, robot)");
  EXPECT_NE(unknown.find("relation 'naer' is not declared (did you mean 'near'?)"),
            std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("<query>:1:1"), std::string::npos) << unknown;
  std::string arity = ErrorOf("near(X)");
  EXPECT_NE(arity.find("'near' has 2 attributes but is used here with 1"), std::string::npos)
      << arity;
  // The database's relations have no declaration in any source to point at.
  EXPECT_NE(arity.find("help: match its declaration, near(a: symbol, b: symbol)\n"),
            std::string::npos)
      << arity;
  EXPECT_EQ(arity.find("declaration at"), std::string::npos) << arity;
  std::string type = ErrorOf("dist(X, robot)");
  EXPECT_NE(type.find("type mismatch"), std::string::npos) << type;
  std::string ungrounded = ErrorOf("near(X, _), Y > 1");
  EXPECT_NE(ungrounded.find("'Y' is not grounded"), std::string::npos) << ungrounded;
}

}  // namespace
}  // namespace semloc::rules

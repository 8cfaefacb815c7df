#include "context/context_facts.h"

#include <gtest/gtest.h>

#include <array>

namespace semloc::context {
namespace {

log::Detection Det(const std::string& id, double range, double bearing) {
  log::Detection d;
  d.id = id;
  d.label = "x";
  d.range = range;
  d.bearing = bearing;
  return d;
}

TEST(ContextFactsTest, FrameBecomesTableIStyleFacts) {
  SymbolModel model(map::DefaultSymbols());  // nearby < 1.5 <= near < 4 <= far
  // d1: 1.0 m at 0.6 rad (34 deg left): nearby, left_front.
  // d2: 5.0 m straight ahead: far, front. o-o distance
  // sqrt(1 + 25 - 10 cos 0.6) = 4.21 m (far band); d2 is right of d1.
  std::vector<log::Detection> dets = {Det("d1", 1.0, 0.6), Det("d2", 5.0, 0.0)};
  std::vector<ContextFact> facts = FrameContext(model, dets);
  std::vector<std::string> got;
  for (const auto& f : facts) got.push_back(f.relation + "(" + f.subject + "," + f.object + ")");
  std::vector<std::string> want = {"nearby(d1,robot)", "left_front(d1,robot)", "right_far(d1,d2)",
                                   "far(d2,robot)",    "front(d2,robot)",      "left_far(d2,d1)"};
  EXPECT_EQ(got, want);
  for (const auto& f : facts) {
    EXPECT_GT(f.probability, 0.0);
    EXPECT_LE(f.probability, 1.0);
  }

  kb::Database db;
  AssertContext(model, facts, db);
  ASSERT_NE(db.Find("right_far"), nullptr);
  EXPECT_EQ(db.Find("right_far")->size(), 1u);
  std::array<kb::Word, 2> t = {kb::FromSymbol(*db.symbols().Find("d1")),
                               kb::FromSymbol(*db.symbols().Find("d2"))};
  EXPECT_TRUE(db.Find("right_far")->Contains(t));
  // Every symbol is declared, used or not.
  ASSERT_NE(db.Find("rear"), nullptr);
  EXPECT_TRUE(db.Find("rear")->empty());
}

TEST(ContextFactsTest, EmptyFrameHasNoFacts) {
  SymbolModel model(map::DefaultSymbols());
  EXPECT_TRUE(FrameContext(model, {}).empty());
}

}  // namespace
}  // namespace semloc::context

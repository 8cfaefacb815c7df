#include "rules/frame_session.h"

#include <gtest/gtest.h>

#include <random>

#include "common/error.h"
#include "rules/test_harness.h"

namespace semloc::rules {
namespace {

using testing::RowSet;
using Rows = std::set<std::string>;

// Static map: landmarks with classes and positions; frames bring detections.
// Exercises an incremental stratum (seen, near, reach), a recomputed one
// (negation and aggregation over frame data) and recursion over static data.
constexpr const char* kProgram = R"(
.decl landmark(id: symbol, cls: symbol, x: number)
.decl link(a: number, b: number)
.decl reach(a: number, b: number)
.decl det(d: symbol, cls: symbol, x: number)
.decl seen(d: symbol, id: symbol)
.decl near(d: symbol, b: number)
.decl explained(d: symbol)
.decl rejected(d: symbol)
.decl count_seen(n: number)
.decl lonely(id: symbol)
reach(a, b) :- link(a, b).
reach(a, c) :- reach(a, b), link(b, c).
seen(d, id) :- det(d, c, x), landmark(id, c, lx), x - lx <= 1, lx - x <= 1.
near(d, b) :- det(d, _, x), reach(x, b).
explained(d) :- seen(d, _).
rejected(d) :- det(d, _, _), !explained(d).
count_seen(n) :- n = count : { seen(_, _) }.
lonely(id) :- landmark(id, _, _), !seen(_, id).
)";

struct Frame {
  std::vector<std::tuple<std::string, std::string, int64_t>> dets;
};

void LoadStatic(kb::Database& db, int landmarks) {
  std::string lm, links;
  for (int i = 0; i < landmarks; ++i) {
    lm += "l" + std::to_string(i) + "\t" + (i % 2 ? "door" : "plug") + "\t" +
          std::to_string(i * 3) + "\n";
    links += std::to_string(i) + "\t" + std::to_string(i + 1) + "\n";
  }
  ParseFacts(lm, "landmark.facts", *db.Find("landmark"), db.symbols());
  ParseFacts(links, "link.facts", *db.Find("link"), db.symbols());
}

std::map<std::string, Rows> Snapshot(const kb::Database& db, const AnalyzedProgram& p) {
  std::map<std::string, Rows> out;
  for (const RelationInfo& r : p.relations) out[r.name] = RowSet(db, *db.Find(r.name));
  return out;
}

void InsertFrame(kb::Database& db, FrameSession& session, const Frame& f) {
  for (const auto& [d, c, x] : f.dets) {
    kb::Word t[3] = {kb::FromSymbol(db.symbols().Intern(d)), kb::FromSymbol(db.symbols().Intern(c)),
                     kb::FromNumber(x)};
    session.Insert("det", t);
  }
}

TEST(FrameSessionTest, ClassifiesStrata) {
  AnalyzedProgram program = testing::AnalyzeText(kProgram);
  kb::Database db;
  FrameSession session(program, db, {"det"});
  EXPECT_FALSE(session.IsVolatile("reach"));
  EXPECT_TRUE(session.IsVolatile("seen"));
  EXPECT_FALSE(session.IsRecomputed("seen"));
  EXPECT_FALSE(session.IsRecomputed("near"));
  EXPECT_TRUE(session.IsRecomputed("rejected"));
  EXPECT_TRUE(session.IsRecomputed("count_seen"));
  EXPECT_TRUE(session.IsRecomputed("lonely"));
}

TEST(FrameSessionTest, FramesEqualFromScratchAndStaticStateIsRestored) {
  AnalyzedProgram program = testing::AnalyzeText(kProgram);
  kb::Database db;
  FrameSession session(program, db, {"det"});
  LoadStatic(db, 30);
  session.Materialize();
  std::map<std::string, Rows> static_state = Snapshot(db, program);
  ASSERT_EQ(static_state["lonely"].size(), 30u);
  ASSERT_EQ(static_state["count_seen"], (Rows{"0"}));

  std::mt19937 rng(3);
  for (int frame = 0; frame < 60; ++frame) {
    Frame f;
    int n = static_cast<int>(rng() % 6);
    for (int i = 0; i < n; ++i) {
      f.dets.push_back({"d" + std::to_string(i), rng() % 2 ? "door" : "plug",
                        static_cast<int64_t>(rng() % 100)});
    }
    session.BeginFrame();
    InsertFrame(db, session, f);
    session.Evaluate();
    std::map<std::string, Rows> incremental = Snapshot(db, program);
    session.EndFrame();
    EXPECT_EQ(Snapshot(db, program), static_state) << "frame " << frame;

    // Reference: the whole program from scratch on static + frame facts.
    kb::Database fresh;
    Engine engine(program, fresh);
    LoadStatic(fresh, 30);
    for (const auto& [d, c, x] : f.dets) {
      kb::Word t[3] = {kb::FromSymbol(fresh.symbols().Intern(d)),
                       kb::FromSymbol(fresh.symbols().Intern(c)), kb::FromNumber(x)};
      fresh.Find("det")->Insert(t);
    }
    engine.Run();
    EXPECT_EQ(incremental, Snapshot(fresh, program)) << "frame " << frame;
  }
}

TEST(FrameSessionTest, FrameWorkDoesNotScaleWithStaticData) {
  // Count the rows a frame adds to the incremental relations: they depend
  // on the frame's facts only, whatever the size of the static map.
  AnalyzedProgram program = testing::AnalyzeText(kProgram);
  for (int landmarks : {20, 400}) {
    kb::Database db;
    FrameSession session(program, db, {"det"});
    LoadStatic(db, landmarks);
    session.Materialize();
    session.BeginFrame();
    InsertFrame(db, session, Frame{{{"d0", "door", 3}}});
    session.Evaluate();
    EXPECT_EQ(db.Find("seen")->size() - session.static_size("seen"), 1u);
    EXPECT_EQ(RowSet(db, *db.Find("near"), session.static_size("near")).size(),
              static_cast<size_t>(landmarks - 3));
    session.EndFrame();
  }
}

TEST(FrameSessionTest, MisuseIsReported) {
  AnalyzedProgram program = testing::AnalyzeText(kProgram);
  kb::Database db;
  EXPECT_THROW(FrameSession(program, db, {"nope"}), Error);
  kb::Database db2;
  FrameSession session(program, db2, {"det"});
  EXPECT_THROW(session.BeginFrame(), Error);  // before Materialize
  session.Materialize();
  session.BeginFrame();
  kb::Word t[2] = {0, 0};
  EXPECT_THROW(session.Insert("link", t), Error);  // not a frame relation
  session.EndFrame();
  AnalyzedProgram bad = testing::AnalyzeText(
      ".decl a(x: number)\n.decl b(x: number)\n.decl c(x: number)\nb(x) :- a(x), !c(x).\n");
  kb::Database db3;
  EXPECT_NO_THROW(FrameSession(bad, db3, {"c"}));
  kb::Database db4;
  EXPECT_THROW(FrameSession(bad, db4, {"c", "b"}), Error);  // b is recomputed
}

TEST(FrameSessionTest, LimitInFrameLeavesSessionUsable) {
  AnalyzedProgram program = testing::AnalyzeText(
      ".decl seed(x: number)\n.decl n(x: number)\nn(x) :- seed(x).\nn(x + 1) :- n(x), x < "
      "100000000.\n");
  kb::Database db;
  EngineOptions options;
  options.max_tuples = 1000;
  FrameSession session(program, db, {"seed"}, options);
  session.Materialize();
  session.BeginFrame();
  kb::Word t[1] = {kb::FromNumber(0)};
  session.Insert("seed", t);
  try {
    session.Evaluate();
    FAIL() << "expected a limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kLimit);
  }
  session.EndFrame();
  EXPECT_EQ(db.Find("n")->size(), 0u);
  EXPECT_EQ(db.Find("seed")->size(), 0u);
}

}  // namespace
}  // namespace semloc::rules

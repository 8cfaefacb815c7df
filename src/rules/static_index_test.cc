#include "rules/static_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <random>

#include "common/error.h"
#include "kb/database.h"
#include "rules/frame_session.h"
#include "rules/test_harness.h"

namespace semloc::rules {
namespace {

using kb::FromNumber;
using kb::Word;

using Hits = std::vector<std::pair<uint32_t, std::vector<Word>>>;

// What kb::Relation's own index returns for `key`: the reference.
Hits RelationLookup(const kb::Relation& rel, kb::ColumnMask mask, std::span<const Word> key) {
  Hits out;
  rel.Lookup(mask, key, [&](uint32_t r) {
    std::span<const Word> t = rel.Row(r);
    out.push_back({r, std::vector<Word>(t.begin(), t.end())});
  });
  return out;
}

Hits StaticLookup(const StaticIndex& index, std::span<const Word> key) {
  Hits out;
  index.Lookup(key, [&](uint32_t r, const Word* t) {
    out.push_back({r, std::vector<Word>(t, t + index.arity())});
  });
  return out;
}

TEST(StaticIndexTest, SameRowsInSameOrderAsRelationIndexForEveryMask) {
  kb::Relation rel("r",
                   {kb::ColumnType::kNumber, kb::ColumnType::kNumber, kb::ColumnType::kNumber});
  std::mt19937_64 rng(7);
  // Small value ranges: many rows per key, and keys absent from the data.
  for (int i = 0; i < 3000; ++i) {
    Word t[3] = {FromNumber(static_cast<int64_t>(rng() % 40)),
                 FromNumber(static_cast<int64_t>(rng() % 25)),
                 FromNumber(static_cast<int64_t>(rng() % 9))};
    rel.Insert(t);
  }
  for (kb::ColumnMask mask = 1; mask < 8; ++mask) {
    rel.EnsureIndex(mask);
    StaticIndex index(rel, mask);
    EXPECT_EQ(index.size(), rel.size());
    size_t bound = static_cast<size_t>(std::popcount(mask));
    size_t hits = 0;
    for (int probe = 0; probe < 400; ++probe) {
      std::vector<Word> key;
      for (size_t i = 0; i < bound; ++i)
        key.push_back(FromNumber(static_cast<int64_t>(rng() % 45)));
      Hits want = RelationLookup(rel, mask, key);
      ASSERT_EQ(StaticLookup(index, key), want) << "mask " << mask << " probe " << probe;
      hits += want.size();
    }
    EXPECT_GT(hits, 0u) << "mask " << mask;  // the probes did find rows
  }
}

TEST(StaticIndexTest, AbsentKeysEarlyStopAndEmptyRelation) {
  kb::Relation rel("r", {kb::ColumnType::kNumber, kb::ColumnType::kNumber});
  StaticIndex empty(rel, 1);
  Word k[1] = {FromNumber(1)};
  EXPECT_TRUE(StaticLookup(empty, k).empty());
  EXPECT_EQ(empty.keys(), 0u);
  for (int i = 0; i < 10; ++i) {
    Word t[2] = {FromNumber(1), FromNumber(i)};
    rel.Insert(t);
  }
  StaticIndex index(rel, 1);
  EXPECT_EQ(index.keys(), 1u);
  Word absent[1] = {FromNumber(2)};
  EXPECT_TRUE(StaticLookup(index, absent).empty());
  int calls = 0;
  index.Lookup(k, [&](uint32_t r, const Word* t) -> bool {
    EXPECT_EQ(r, 9u - static_cast<uint32_t>(calls));  // newest first
    EXPECT_EQ(kb::ToNumber(t[1]), 9 - calls);
    return ++calls < 3;
  });
  EXPECT_EQ(calls, 3);
}

// The tables moved into storage the caller owns (Engine::FreezeStatic's one
// block) answer exactly as before, after the index's own copies are gone.
TEST(StaticIndexTest, TablesMovedToOutsideStorageAnswerTheSame) {
  kb::Relation rel("r", {kb::ColumnType::kNumber, kb::ColumnType::kNumber});
  std::mt19937_64 rng(11);
  for (int i = 0; i < 500; ++i) {
    Word t[2] = {FromNumber(static_cast<int64_t>(rng() % 30)),
                 FromNumber(static_cast<int64_t>(rng() % 1000))};
    rel.Insert(t);
  }
  rel.EnsureIndex(1);
  StaticIndex index(rel, 1);
  std::vector<Hits> before;
  for (int64_t key = 0; key < 35; ++key) {
    Word k[1] = {FromNumber(key)};
    before.push_back(StaticLookup(index, k));
  }
  const size_t bytes = index.Bytes();
  ASSERT_GT(bytes, 0u);
  ASSERT_EQ(bytes % 64, 0u);
  std::vector<uint64_t> storage(bytes / 8 + 1, 0);  // 8-byte aligned
  auto* at = reinterpret_cast<std::byte*>(storage.data());
  index.MoveTablesTo(at);
  StaticIndex moved = std::move(index);  // the vector of indexes may move it
  EXPECT_EQ(moved.Bytes(), bytes);
  for (int64_t key = 0; key < 35; ++key) {
    Word k[1] = {FromNumber(key)};
    EXPECT_EQ(StaticLookup(moved, k), before[key]) << key;
    EXPECT_EQ(StaticLookup(moved, k), RelationLookup(rel, 1, k)) << key;
  }
  EXPECT_EQ(storage.back(), 0u);  // wrote only Bytes() bytes
}

// Rules that derive a frozen relation never run again, so the engine builds
// no static index for their lookups: only the frame rules' lookups get one.
TEST(StaticIndexTest, NoStaticIndexForRulesDerivingFrozenRelations) {
  const char* program_text =
      ".decl e(a: number, b: number)\n.decl s(a: number, b: number)\n"
      ".decl q(a: number)\n.decl out(a: number, b: number)\n"
      "s(a, c) :- e(a, b), e(b, c).\n"  // static: e looked up by column 0
      "out(a, b) :- q(a), s(a, b).\n";  // frame rule: s looked up by column 0
  testing::Harness h(program_text);
  h.Facts("e", "1\t2\n2\t3\n3\t4\n");
  h.Facts("q", "1\n2\n");
  h.Run();
  const AnalyzedProgram& p = h.program();
  std::vector<bool> frozen(p.relations.size(), false);
  frozen[p.RelationId("e")] = frozen[p.RelationId("s")] = true;
  h.engine().FreezeStatic(frozen);
  const size_t only_s = h.engine().StaticIndexBytes();
  EXPECT_EQ(only_s, StaticIndex(*h.db().Find("s"), 1).Bytes());
  h.db().Find("out")->Clear();
  h.Run();  // the static rule runs again (through kb indexes), same result
  EXPECT_EQ(h.Rows("out"), (std::set<std::string>{"1,3", "2,4"}));
  EXPECT_EQ(h.Rows("s"), (std::set<std::string>{"1,3", "2,4"}));
}

TEST(StaticIndexTest, RejectsMasksOutsideTheRelationAndWrongKeys) {
  kb::Relation rel("r", {kb::ColumnType::kNumber, kb::ColumnType::kNumber});
  EXPECT_THROW(StaticIndex(rel, 0), Error);
  EXPECT_THROW(StaticIndex(rel, 4), Error);
  StaticIndex index(rel, 3);
  Word k[1] = {0};
  EXPECT_THROW(index.Lookup(std::span<const Word>(k, 1), [](uint32_t, const Word*) {}), Error);
}

// A frozen relation that changes after all must not be served stale rows:
// the engine falls back to the relation's own index.
TEST(StaticIndexTest, EngineFallsBackWhenAFrozenRelationChanges) {
  testing::Harness h(
      ".decl e(a: number, b: number)\n.decl q(a: number)\n.decl out(a: number, b: number)\n"
      "out(a, b) :- q(a), e(a, b).\n");
  h.Facts("e", "1\t2\n1\t3\n2\t4\n");
  h.Facts("q", "1\n");
  h.Run();
  EXPECT_EQ(h.Rows("out"), (std::set<std::string>{"1,2", "1,3"}));
  const AnalyzedProgram& p = h.program();
  std::vector<bool> frozen(p.relations.size(), false);
  frozen[p.RelationId("e")] = true;
  h.engine().FreezeStatic(frozen);
  EXPECT_GT(h.engine().StaticIndexBytes(), 0u);
  h.Facts("e", "1\t5\n");  // e changes after it was frozen
  h.db().Find("out")->Clear();
  h.Run();
  EXPECT_EQ(h.Rows("out"), (std::set<std::string>{"1,2", "1,3", "1,5"}));
}

// Frames read static relations through static indexes; a frame's results
// equal those of the same session's relations read through kb indexes
// (Engine without FreezeStatic), row order included.
TEST(StaticIndexTest, FrameResultsInSameOrderAsWithoutStaticIndexes) {
  const char* program_text = R"(
.decl cell(x: number, y: number, l: number)
.decl det(d: number, x: number, y: number)
.decl hit(d: number, l: number)
.decl miss(d: number)
hit(d, l) :- det(d, x, y), cell(x, y, l).
hit(d, l) :- det(d, x, y), x1 = x + 1, cell(x1, y, l).
miss(d) :- det(d, x, _), !cell(x, _, _).
)";
  AnalyzedProgram program = testing::AnalyzeText(program_text);
  kb::Database frozen_db, plain_db;
  FrameSession session(program, frozen_db, {"det"});
  Engine plain(program, plain_db);
  std::mt19937_64 rng(11);
  for (int i = 0; i < 500; ++i) {
    Word t[3] = {FromNumber(static_cast<int64_t>(rng() % 30)),
                 FromNumber(static_cast<int64_t>(rng() % 30)), FromNumber(i)};
    frozen_db.Find("cell")->Insert(t);
    plain_db.Find("cell")->Insert(t);
  }
  session.Materialize();
  EXPECT_GT(session.engine().StaticIndexBytes(), 0u);
  for (int frame = 0; frame < 20; ++frame) {
    std::vector<std::array<Word, 3>> dets;
    for (int i = 0; i < 8; ++i) {
      dets.push_back({FromNumber(i), FromNumber(static_cast<int64_t>(rng() % 34)),
                      FromNumber(static_cast<int64_t>(rng() % 30))});
    }
    session.BeginFrame();
    for (const auto& d : dets) session.Insert("det", d);
    session.Evaluate();
    plain_db.Find("hit")->Clear();
    plain_db.Find("miss")->Clear();
    plain_db.Find("det")->Clear();
    for (const auto& d : dets) plain_db.Find("det")->Insert(d);
    plain.Run();
    for (const char* name : {"hit", "miss"}) {
      const kb::Relation& a = *frozen_db.Find(name);
      const kb::Relation& b = *plain_db.Find(name);
      ASSERT_EQ(a.size(), b.size()) << name << " frame " << frame;
      for (uint32_t r = 0; r < a.size(); ++r) {
        EXPECT_TRUE(std::ranges::equal(a.Row(r), b.Row(r))) << name << " row " << r;
      }
    }
    session.EndFrame();
  }
}

}  // namespace
}  // namespace semloc::rules

#include "kb/relation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "common/error.h"

namespace semloc::kb {
namespace {

using Tuple = std::vector<Word>;

Relation Ternary() {
  return Relation("t", {ColumnType::kSymbol, ColumnType::kNumber, ColumnType::kFloat});
}

// Rows matching `key` on `mask`, by scanning every row (newest first, as the
// index reports them).
std::vector<uint32_t> BruteForce(const Relation& r, ColumnMask mask, const Tuple& key) {
  std::vector<uint32_t> rows;
  for (uint32_t i = static_cast<uint32_t>(r.size()); i-- > 0;) {
    auto row = r.Row(i);
    size_t k = 0;
    bool match = true;
    for (size_t c = 0; c < r.arity(); ++c) {
      if (mask & (1u << c)) match = match && row[c] == key[k++];
    }
    if (match) rows.push_back(i);
  }
  if (mask == 0) std::reverse(rows.begin(), rows.end());  // a scan is in insertion order
  return rows;
}

std::vector<uint32_t> Indexed(const Relation& r, ColumnMask mask, const Tuple& key) {
  std::vector<uint32_t> rows;
  r.Lookup(mask, key, [&](uint32_t row) { rows.push_back(row); });
  return rows;
}

Tuple KeyOf(std::span<const Word> row, ColumnMask mask) {
  Tuple key;
  for (size_t c = 0; c < row.size(); ++c) {
    if (mask & (1u << c)) key.push_back(row[c]);
  }
  return key;
}

// Checks every mask with keys taken from present rows and from random values.
void ExpectLookupsMatchBruteForce(const Relation& r, std::mt19937_64& rng) {
  std::uniform_int_distribution<Word> small(0, 9);
  for (ColumnMask mask = 0; mask < 8; ++mask) {
    if (!r.HasIndex(mask)) continue;
    for (int probe = 0; probe < 40; ++probe) {
      Tuple key;
      if (!r.empty() && probe % 2 == 0) {
        key = KeyOf(r.Row(static_cast<uint32_t>(rng() % r.size())), mask);
      } else {
        key =
            KeyOf(Tuple{small(rng), small(rng), FromFloat(static_cast<double>(small(rng)))}, mask);
      }
      ASSERT_EQ(Indexed(r, mask, key), BruteForce(r, mask, key)) << "mask " << mask;
    }
  }
}

TEST(RelationTest, EmptyRelation) {
  Relation r = Ternary();
  EXPECT_EQ(r.size(), 0u);
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.arity(), 3u);
  EXPECT_FALSE(r.Contains(Tuple{1, 2, 3}));
  r.EnsureIndex(0b010);
  EXPECT_TRUE(Indexed(r, 0b010, Tuple{2}).empty());
  EXPECT_TRUE(Indexed(r, 0, Tuple{}).empty());
  r.Truncate(0);
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.attribute_names(), (std::vector<std::string>{"a0", "a1", "a2"}));
}

TEST(RelationTest, SetSemanticsAndInsertionOrder) {
  Relation r("edge", {ColumnType::kNumber, ColumnType::kNumber}, {"from", "to"});
  EXPECT_TRUE(r.Insert(Tuple{3, 4}));
  EXPECT_TRUE(r.Insert(Tuple{1, 2}));
  EXPECT_FALSE(r.Insert(Tuple{3, 4}));
  EXPECT_TRUE(r.Insert(Tuple{4, 3}));
  EXPECT_FALSE(r.Insert(Tuple{1, 2}));
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(Tuple(r.Row(0).begin(), r.Row(0).end()), (Tuple{3, 4}));
  EXPECT_EQ(Tuple(r.Row(1).begin(), r.Row(1).end()), (Tuple{1, 2}));
  EXPECT_EQ(Tuple(r.Row(2).begin(), r.Row(2).end()), (Tuple{4, 3}));
  EXPECT_TRUE(r.Contains(Tuple{4, 3}));
  EXPECT_FALSE(r.Contains(Tuple{4, 4}));
  EXPECT_EQ(Indexed(r, 0, {}), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(r.attribute_names()[1], "to");
}

TEST(RelationTest, AllThreeTypesKeepTheirBits) {
  Relation r = Ternary();
  const double values[] = {0.0,
                           -0.0,
                           1.5,
                           -1e308,
                           std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::infinity()};
  for (double v : values) {
    EXPECT_TRUE(r.Insert(
        Tuple{FromSymbol(7), FromNumber(std::numeric_limits<int64_t>::min()), FromFloat(v)}));
  }
  // 0.0 and -0.0 are different bit patterns, hence different tuples.
  EXPECT_EQ(r.size(), std::size(values));
  for (uint32_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ(ToSymbol(r.Row(i)[0]), 7u);
    EXPECT_EQ(ToNumber(r.Row(i)[1]), std::numeric_limits<int64_t>::min());
    EXPECT_EQ(FromFloat(ToFloat(r.Row(i)[2])), FromFloat(values[i]));
  }
  EXPECT_EQ(ToNumber(FromNumber(-1)), -1);
  EXPECT_EQ(ToNumber(FromNumber(std::numeric_limits<int64_t>::max())),
            std::numeric_limits<int64_t>::max());
}

TEST(RelationTest, LookupOnEveryMaskMatchesBruteForce) {
  std::mt19937_64 rng(20261214);
  Relation r = Ternary();
  for (ColumnMask mask = 1; mask < 8; ++mask) r.EnsureIndex(mask);
  std::uniform_int_distribution<Word> small(0, 9);
  // Half the indexes exist before the inserts, half are built afterwards.
  for (int i = 0; i < 600; ++i) {
    r.Insert(Tuple{small(rng), small(rng), FromFloat(static_cast<double>(small(rng)))});
  }
  Relation late = Ternary();
  for (uint32_t i = 0; i < r.size(); ++i) late.Insert(r.Row(i));
  for (ColumnMask mask = 1; mask < 8; ++mask) late.EnsureIndex(mask);
  EXPECT_GT(r.size(), 400u);  // small domains: many duplicates were refused
  EXPECT_LT(r.size(), 600u);
  ExpectLookupsMatchBruteForce(r, rng);
  ExpectLookupsMatchBruteForce(late, rng);
}

// Rows present when an index is built (or at Freeze) are packed per key;
// later rows chain in front of them. Lookups must see both parts newest
// first, and truncating into the packed part must lay the index out again.
TEST(RelationTest, PackedAndChainedRowsLookUpAlike) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<Word> small(0, 9);
  auto random_tuple = [&] {
    return Tuple{small(rng), small(rng), FromFloat(static_cast<double>(small(rng)))};
  };
  Relation r = Ternary();
  for (int i = 0; i < 300; ++i) r.Insert(random_tuple());
  for (ColumnMask mask = 1; mask < 8; ++mask) r.EnsureIndex(mask);  // packs 300 rows
  const size_t packed = r.size();
  for (int i = 0; i < 200; ++i) r.Insert(random_tuple());  // chained
  ExpectLookupsMatchBruteForce(r, rng);
  r.Freeze();  // everything packed
  ExpectLookupsMatchBruteForce(r, rng);
  for (int i = 0; i < 100; ++i) r.Insert(random_tuple());
  ExpectLookupsMatchBruteForce(r, rng);
  const size_t frozen = r.size() - 100;
  r.Truncate(frozen + 40);  // only chained rows go
  ExpectLookupsMatchBruteForce(r, rng);
  r.Truncate(packed / 2);  // into the packed rows
  EXPECT_EQ(r.size(), packed / 2);
  ExpectLookupsMatchBruteForce(r, rng);
  for (int i = 0; i < 100; ++i) r.Insert(random_tuple());
  ExpectLookupsMatchBruteForce(r, rng);
  r.Truncate(0);
  EXPECT_TRUE(Indexed(r, 0b001, Tuple{3}).empty());
  for (int i = 0; i < 50; ++i) r.Insert(random_tuple());
  ExpectLookupsMatchBruteForce(r, rng);
}

TEST(RelationTest, InsertBatchActsAsInsertsInOrder) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<Word> small(0, 30);
  Relation one("one", {ColumnType::kNumber, ColumnType::kNumber});
  Relation batched("batched", {ColumnType::kNumber, ColumnType::kNumber});
  batched.EnsureIndex(0b01);
  // Batches of several sizes, with duplicates inside a batch and against
  // earlier ones, across many rehashes of the dedup table.
  for (size_t count : {1, 5, 32, 33, 64, 100, 1000, 3000}) {
    Tuple words;
    for (size_t i = 0; i < count; ++i) {
      words.push_back(small(rng));  // 31 x 31 values: many duplicates
      words.push_back(small(rng));
    }
    std::vector<char> expected;
    for (size_t i = 0; i < count; ++i) {
      expected.push_back(one.Insert(std::span<const Word>(words.data() + 2 * i, 2)));
    }
    bool is_new[3000];
    batched.InsertBatch(words, count, is_new);
    for (size_t i = 0; i < count; ++i) ASSERT_EQ(is_new[i], expected[i] != 0) << count << " " << i;
  }
  ASSERT_EQ(batched.size(), one.size());
  for (uint32_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(Tuple(batched.Row(i).begin(), batched.Row(i).end()),
              Tuple(one.Row(i).begin(), one.Row(i).end()));
  }
  EXPECT_EQ(Indexed(batched, 0b01, Tuple{5}).size(), BruteForce(batched, 0b01, Tuple{5}).size());
  bool unused[1];
  EXPECT_THROW(batched.InsertBatch(Tuple{1, 2, 3}, 1, unused), Error);
}

TEST(RelationTest, TruncateRestoresIndexesAndDedup) {
  std::mt19937_64 rng(7);
  Relation r = Ternary();
  for (ColumnMask mask = 1; mask < 8; ++mask) {
    if (mask != 0b100) r.EnsureIndex(mask);
  }
  std::uniform_int_distribution<Word> small(0, 9);
  auto random_tuple = [&] {
    return Tuple{small(rng), small(rng), FromFloat(static_cast<double>(small(rng)))};
  };
  for (int i = 0; i < 300; ++i) r.Insert(random_tuple());
  for (int round = 0; round < 20; ++round) {
    const size_t before = r.size();
    std::set<Tuple> kept;
    for (uint32_t i = 0; i < before; ++i) kept.insert(Tuple(r.Row(i).begin(), r.Row(i).end()));
    // A frame appends facts (some duplicates of kept ones) and drops them again.
    std::vector<Tuple> added;
    for (int i = 0; i < 200; ++i) {
      Tuple t = random_tuple();
      if (r.Insert(t)) added.push_back(t);
    }
    for (const Tuple& t : added) EXPECT_EQ(kept.count(t), 0u);
    ExpectLookupsMatchBruteForce(r, rng);
    const size_t cut = before - (round % 3 == 0 ? std::min<size_t>(before, 5) : 0);
    r.Truncate(cut);
    ASSERT_EQ(r.size(), cut);
    for (const Tuple& t : added) EXPECT_FALSE(r.Contains(t));
    for (uint32_t i = 0; i < r.size(); ++i) EXPECT_TRUE(r.Contains(r.Row(i)));
    ExpectLookupsMatchBruteForce(r, rng);
    if (round == 10) r.EnsureIndex(0b100);  // an index built between frames
  }
  r.Clear();
  EXPECT_TRUE(r.empty());
  ExpectLookupsMatchBruteForce(r, rng);
  EXPECT_TRUE(r.Insert(Tuple{1, 1, 1}));
  EXPECT_EQ(Indexed(r, 0b001, Tuple{1}), (std::vector<uint32_t>{0}));
}

TEST(RelationTest, GrowsPastManyRehashes) {
  Relation r("pair", {ColumnType::kNumber, ColumnType::kNumber});
  r.EnsureIndex(0b10);
  for (int64_t i = 0; i < 50000; ++i)
    EXPECT_TRUE(r.Insert(Tuple{FromNumber(i), FromNumber(i % 97)}));
  for (int64_t i = 0; i < 50000; ++i)
    EXPECT_FALSE(r.Insert(Tuple{FromNumber(i), FromNumber(i % 97)}));
  EXPECT_EQ(r.size(), 50000u);
  size_t count = 0;
  r.Lookup(0b10, Tuple{FromNumber(5)}, [&](uint32_t row) {
    EXPECT_EQ(ToNumber(r.Row(row)[1]), 5);
    ++count;
  });
  EXPECT_EQ(count, 50000u / 97 + (5 < 50000 % 97 ? 1 : 0));
  // Payload of a binary tuple: 16 bytes of words plus the dedup slots.
  EXPECT_GE(r.PayloadBytes(), 50000u * 16);
  EXPECT_GT(r.IndexBytes(), 50000u * 4);
  r.Truncate(10);
  EXPECT_EQ(r.size(), 10u);
  count = 0;
  r.Lookup(0b10, Tuple{FromNumber(5)}, [&](uint32_t row) {
    EXPECT_EQ(row, 5u);
    ++count;
  });
  EXPECT_EQ(count, 1u);
}

TEST(RelationTest, LookupStopsEarlyWhenFnReturnsFalse) {
  Relation r("p", {ColumnType::kNumber, ColumnType::kNumber});
  r.EnsureIndex(0b01);
  for (Word i = 0; i < 10; ++i) r.Insert(Tuple{1, i});
  int seen = 0;
  r.Lookup(0b01, Tuple{1}, [&](uint32_t) { return ++seen < 3; });
  EXPECT_EQ(seen, 3);
  seen = 0;
  r.Lookup(0, {}, [&](uint32_t) { return ++seen < 4; });
  EXPECT_EQ(seen, 4);
}

TEST(RelationTest, InsertDuringLookupDoesNotDisturbIt) {
  Relation r("p", {ColumnType::kNumber, ColumnType::kNumber});
  r.EnsureIndex(0b01);
  for (Word i = 0; i < 4; ++i) r.Insert(Tuple{1, i});
  std::vector<Word> seen;
  r.Lookup(0b01, Tuple{1}, [&](uint32_t row) {
    seen.push_back(r.Row(row)[1]);
    for (Word j = 0; j < 100; ++j) r.Insert(Tuple{2 + j, row});  // forces rehashes
  });
  EXPECT_EQ(seen, (std::vector<Word>{3, 2, 1, 0}));
}

TEST(RelationTest, NullaryRelationHoldsAtMostOneTuple) {
  Relation r("flag", {});
  EXPECT_FALSE(r.Contains(Tuple{}));
  EXPECT_TRUE(r.Insert(Tuple{}));
  EXPECT_FALSE(r.Insert(Tuple{}));
  EXPECT_EQ(r.size(), 1u);
  EXPECT_TRUE(r.Contains(Tuple{}));
  r.Truncate(0);
  EXPECT_FALSE(r.Contains(Tuple{}));
}

TEST(RelationTest, MisuseIsAnErrorNotUndefinedBehaviour) {
  Relation r("p", {ColumnType::kNumber, ColumnType::kNumber});
  EXPECT_THROW(r.Insert(Tuple{1}), Error);
  EXPECT_FALSE(r.Contains(Tuple{1, 2, 3}));
  EXPECT_THROW(r.EnsureIndex(0b100), Error);
  EXPECT_THROW(r.Lookup(0b01, Tuple{1}, [](uint32_t) {}), Error);  // no index yet
  r.EnsureIndex(0b01);
  EXPECT_THROW(r.Lookup(0b01, Tuple{1, 2}, [](uint32_t) {}), Error);
  EXPECT_THROW(Relation("wide", std::vector<ColumnType>(33, ColumnType::kNumber)), Error);
  EXPECT_THROW(Relation("named", {ColumnType::kNumber}, {"a", "b"}), Error);
}

TEST(RelationTest, MovedRelationKeepsItsTuples) {
  Relation r("p", {ColumnType::kNumber});
  r.Insert(Tuple{42});
  Relation moved = std::move(r);
  EXPECT_TRUE(moved.Contains(Tuple{42}));
  EXPECT_EQ(moved.name(), "p");
}

}  // namespace
}  // namespace semloc::kb

#include "kb/hash.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <unordered_set>
#include <vector>

namespace semloc::kb {
namespace {

TEST(KbHash, ColumnsHashLikeTheGatheredKey) {
  const std::vector<Word> row = {7, 11, 13, 17, 19};
  const std::vector<uint32_t> columns = {1, 3, 4};
  const std::vector<Word> key = {11, 17, 19};
  EXPECT_EQ(HashColumns(row.data(), columns), HashWords(key));
  EXPECT_NE(HashColumns(row.data(), std::vector<uint32_t>{0, 3, 4}), HashWords(key));
}

TEST(KbHash, WordOrderAndLengthMatter) {
  const std::vector<Word> ab = {1, 2}, ba = {2, 1}, a = {1}, a0 = {1, 0};
  EXPECT_NE(HashWords(ab), HashWords(ba));
  EXPECT_NE(HashWords(a), HashWords(a0));
  EXPECT_EQ(HashWords(ab), HashWords(std::vector<Word>{1, 2}));
}

TEST(KbHash, FinalizerSpreadsSmallKeysOverLowAndHighBits) {
  // Consecutive ids (the common key) must land in distinct home slots of a
  // small table and distinct top-5-bit tags about evenly.
  std::unordered_set<uint64_t> low;
  std::vector<int> tags(32, 0);
  for (uint64_t i = 0; i < 4096; ++i) {
    const uint64_t h = Finalize(i);
    low.insert(h & 0xffff);
    ++tags[h >> 59];
  }
  EXPECT_GT(low.size(), 3900u);  // ~3970 expected for 4096 balls in 65536 bins
  for (int count : tags) {
    EXPECT_GT(count, 64);  // 128 expected per tag
    EXPECT_LT(count, 192);
  }
  EXPECT_EQ(Finalize(0), 0u);  // a bijection fixing 0: tables must not rely on Finalize(0)
  EXPECT_NE(HashWords(std::vector<Word>{}), 0u);  // hence the seed
}

}  // namespace
}  // namespace semloc::kb

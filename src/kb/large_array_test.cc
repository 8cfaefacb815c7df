#include "kb/large_array.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <numeric>

namespace semloc::kb {
namespace {

// Resident set size of this process in bytes (/proc/self/statm, 2nd field).
size_t ResidentBytes() {
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  unsigned long size = 0, resident = 0;
  const int got = std::fscanf(f, "%lu %lu", &size, &resident);
  std::fclose(f);
  return got == 2 ? resident * static_cast<size_t>(sysconf(_SC_PAGESIZE)) : 0;
}

TEST(KbLargeArray, BigBuffersAreHugePageAlignedAndKeepTheirContentsWhenGrown) {
  LargeArray<uint64_t> a;
  for (uint64_t i = 0; i < (uint64_t{3} << 20) / 8; ++i) a.push_back(i * 7);  // grows past 2 MiB
  EXPECT_EQ(reinterpret_cast<uintptr_t>(a.data()) % kHugePage, 0u);
  for (uint64_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], i * 7) << i;
  LargeArray<uint32_t> small(100);
  std::iota(small.begin(), small.end(), 0u);
  EXPECT_EQ(small[99], 99u);
}

TEST(KbLargeArray, FreedBigBuffersLeaveTheResidentSet) {
  // A 64 MiB table, touched, then freed: its memory must leave the process
  // at once (through malloc's heap a freed block below live ones stays
  // resident, which is what inflated the rule engine's peak RSS).
  const size_t before = ResidentBytes();
  if (before == 0) GTEST_SKIP() << "no /proc/self/statm";
  size_t while_held = 0;
  {
    LargeArray<uint64_t> table(size_t{64} << 17);  // 64 MiB of words, zero-filled
    for (size_t i = 0; i < table.size(); i += 512) table[i] = i;
    while_held = ResidentBytes();
    EXPECT_GT(while_held, before + (size_t{48} << 20));
  }
  const size_t after = ResidentBytes();
  EXPECT_LT(after, while_held - (size_t{48} << 20));
}

}  // namespace
}  // namespace semloc::kb

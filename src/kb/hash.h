// Hashing of tuples and keys (sequences of 64-bit Words) for the fact
// store's tables and the rule engine's static indexes.
//
// Contract:
//  - Finalize(x) is Murmur3's 64-bit finalizer: a bijection with full
//    avalanche, so both the low bits (a table's home slot) and the top bits
//    (a dedup tag, a filter bit) of the result are usable.
//  - HashWords(words) folds each word with a cheap step and finalizes once;
//    the same words give the same hash in every table and every run (no
//    per-process seed), so layouts and iteration orders are deterministic.
//  - HashColumns(row, columns) equals HashWords of row[columns[0]],
//    row[columns[1]], ...: an index hashes a stored row and a lookup key the
//    same way without copying the key out of the row.
#pragma once

#include <cstdint>
#include <span>

#include "kb/value.h"

namespace semloc::kb {

inline uint64_t Finalize(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}

inline constexpr uint64_t kHashSeed = 0x243f6a8885a308d3ULL;

// Folds one word into a running hash; cheap per word, Finalize mixes.
inline uint64_t HashStep(uint64_t h, Word w) {
  h = (h ^ w) * 0x9e3779b97f4a7c15ULL;
  return h ^ (h >> 29);
}

inline uint64_t HashWords(std::span<const Word> words) {
  uint64_t h = kHashSeed;
  for (Word w : words) h = HashStep(h, w);
  return Finalize(h);
}

template <typename Columns>
inline uint64_t HashColumns(const Word* row, const Columns& columns) {
  uint64_t h = kHashSeed;
  for (auto c : columns) h = HashStep(h, row[c]);
  return Finalize(h);
}

}  // namespace semloc::kb

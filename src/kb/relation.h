// Relation: a typed set of tuples, stored row-major as flat 64-bit words.
//
// Contract:
//  - Set semantics: Insert() of a tuple already present changes nothing and
//    returns false.
//  - Rows are numbered 0..size()-1 in insertion order; Row(i) is stable until
//    Truncate() removes it. Scans run in insertion order, so evaluation and
//    output are deterministic.
//  - Lookups on any pattern of bound columns (a ColumnMask, bit i = column i
//    bound) go through a hash index for that mask, built on first use by
//    EnsureIndex() and maintained by every later Insert()/Truncate().
//  - Truncate(n) removes the rows >= n (the newest ones) in time proportional
//    to the rows removed: the frame-scoped evaluation of the rule engine
//    appends a frame's facts and drops them again with it.
//
// Memory layout (see also docs in kb/README.md): payload arity x 8 bytes per
// row in one std::vector<Word>; the dedup set is an open-addressing table of
// 32-bit row ids (load <= 0.5 -> about 8 bytes per row); each index adds a
// 32-bit chain link per row plus a head table. A binary tuple costs
// 16 + ~8 = ~24 bytes before secondary indexes.
//
// Not thread-safe for writers; concurrent const access is safe once every
// index used has been built (EnsureIndex is not const-safe).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <type_traits>
#include <string>
#include <vector>

#include "kb/value.h"

namespace semloc::kb {

using ColumnMask = uint32_t;  // bit i set: column i is bound; arity <= 32

class Relation {
 public:
  Relation(std::string name, std::vector<ColumnType> types,
           std::vector<std::string> attribute_names = {});
  Relation(Relation&&) noexcept;
  Relation& operator=(Relation&&) noexcept;
  ~Relation();

  const std::string& name() const { return name_; }
  size_t arity() const { return types_.size(); }
  const std::vector<ColumnType>& types() const { return types_; }
  // Attribute names from the declaration ("a0", "a1", ... when not given).
  const std::vector<std::string>& attribute_names() const { return attribute_names_; }

  size_t size() const;
  bool empty() const { return size() == 0; }

  // Adds `tuple` (arity() words); returns true if it was not present.
  bool Insert(std::span<const Word> tuple);
  bool Contains(std::span<const Word> tuple) const;
  // Row `row` as arity() words; row < size().
  std::span<const Word> Row(uint32_t row) const;
  // Removes rows >= n, newest first, keeping every index consistent.
  void Truncate(size_t n);
  void Clear() { Truncate(0); }

  // Builds (once) the index for `mask` so that Lookup(mask, ...) is a hash
  // probe. mask 0 means "no column bound" (a scan) and needs no index.
  void EnsureIndex(ColumnMask mask);
  bool HasIndex(ColumnMask mask) const;

  // Calls fn(row) for every row whose bound columns (mask) equal `key`, where
  // key holds the bound columns' values in column order. The index for mask
  // must exist (EnsureIndex) unless mask == 0. Rows come newest first within
  // one key. fn returns void, or bool false to stop early.
  template <typename Fn>
  void Lookup(ColumnMask mask, std::span<const Word> key, Fn&& fn) const;

  // Bytes used by tuples + dedup set, and by secondary indexes.
  size_t PayloadBytes() const;
  size_t IndexBytes() const;

 private:
  struct Index;
  std::string name_;
  std::vector<ColumnType> types_;
  std::vector<std::string> attribute_names_;
  // Implementation state lives behind the helper below so that the header
  // stays stable while the hash layout is tuned.
  struct Impl;
  std::unique_ptr<Impl> impl_;
  // Iteration primitive used by Lookup: first row of key's chain, next row.
  static constexpr uint32_t kNone = 0xffffffffu;
  uint32_t FirstMatch(ColumnMask mask, std::span<const Word> key) const;
  uint32_t NextMatch(ColumnMask mask, uint32_t row) const;
};

template <typename Fn>
void Relation::Lookup(ColumnMask mask, std::span<const Word> key, Fn&& fn) const {
  if (mask == 0) {
    for (uint32_t r = 0, n = static_cast<uint32_t>(size()); r < n; ++r) {
      if constexpr (std::is_same_v<decltype(fn(r)), bool>) {
        if (!fn(r)) return;
      } else {
        fn(r);
      }
    }
    return;
  }
  for (uint32_t r = FirstMatch(mask, key); r != kNone; r = NextMatch(mask, r)) {
    if constexpr (std::is_same_v<decltype(fn(r)), bool>) {
      if (!fn(r)) return;
    } else {
      fn(r);
    }
  }
}

}  // namespace semloc::kb

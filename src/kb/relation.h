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
// Memory layout (details and measurements in kb/README.md):
//  - tuples: one array of arity x 8-byte words, row-major (16 bytes for a
//    binary tuple);
//  - dedup set: open-addressing table (linear probing, load <= 0.7, power
//    of two) of 32-bit slots = 27-bit row id + 5-bit hash tag, so a probe
//    rarely touches another tuple's words; 5.7..11.4 bytes per row, 8.4 at
//    10^6 rows. A binary tuple costs 24.4 bytes when sized (Reserve), 25.2
//    as grown by doubling, before secondary indexes. At most 2^27 - 1 rows
//    per relation (Error(kLimit) beyond);
//  - each index: an open-addressing table of 16-byte heads (first bound
//    value, newest row, hash) keyed by the bound columns, plus a 32-bit
//    `next` link per row to the next older row of the same key. Truncate
//    pops rows newest first, restoring each head from `next`.
//
// Not thread-safe for writers; concurrent const access is safe once every
// index used has been built (EnsureIndex is not const-safe).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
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

  // Bytes used by tuples + dedup set, and by secondary indexes (allocated
  // capacity, so that the figures are what the process really holds).
  size_t PayloadBytes() const;
  size_t IndexBytes() const;

  // Pre-sizes storage for `rows` tuples (an optimisation for bulk loads).
  void Reserve(size_t rows);

 private:
  struct Index;
  std::string name_;
  std::vector<ColumnType> types_;
  std::vector<std::string> attribute_names_;
  // Implementation state lives behind the helper below so that the header
  // stays stable while the hash layout is tuned.
  struct Impl;
  std::unique_ptr<Impl> impl_;
  // Iteration primitive used by Lookup: the index for a mask (throws
  // Error(kRuntime) when EnsureIndex was not called), the newest row of key's
  // chain, the next older row of the same key. Row ids are re-read on every
  // step, so fn may insert into this relation while a lookup runs (the new
  // rows are not visited).
  static constexpr uint32_t kNone = 0xffffffffu;
  const Index* IndexFor(ColumnMask mask) const;
  uint32_t FirstMatch(const Index* index, std::span<const Word> key) const;
  static uint32_t NextMatch(const Index* index, uint32_t row);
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
  const Index* index = IndexFor(mask);
  for (uint32_t r = FirstMatch(index, key); r != kNone; r = NextMatch(index, r)) {
    if constexpr (std::is_same_v<decltype(fn(r)), bool>) {
      if (!fn(r)) return;
    } else {
      fn(r);
    }
  }
}

}  // namespace semloc::kb

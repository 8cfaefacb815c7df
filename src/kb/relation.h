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
//    value, newest row, hash) keyed by the bound columns; the rows present
//    when the index was built (or last frozen) are "packed": listed per key
//    contiguously, newest first, in one array (4 bytes per row + 4 per
//    key), so a lookup reads them in sequence and prefetches ahead. Rows
//    added later get a 32-bit `next` link to the next older row of the same
//    key (a packed row's `next` holds its position in the packed array).
//    Truncate pops rows newest first, restoring each head from `next`;
//    truncating into the packed rows lays the index out again.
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
  // Inserts `count` tuples (row-major in `tuples`, arity() words each) in
  // order, with the effect of `count` Insert() calls; is_new[i] tells
  // whether tuple i was added. The dedup slots of the whole batch are
  // prefetched before the first probe so that their cache misses overlap
  // (the rule engine inserts a clause's derivations this way).
  void InsertBatch(std::span<const Word> tuples, size_t count, bool* is_new);
  bool Contains(std::span<const Word> tuple) const;
  // Row `row` as arity() words; row < size().
  std::span<const Word> Row(uint32_t row) const {
    return {rows_ + size_t{row} * types_.size(), types_.size()};
  }
  // Removes rows >= n, newest first, keeping every index consistent.
  void Truncate(size_t n);
  void Clear() { Truncate(0); }

  // Builds (once) the index for `mask` so that Lookup(mask, ...) is a hash
  // probe. mask 0 means "no column bound" (a scan) and needs no index.
  void EnsureIndex(ColumnMask mask);
  bool HasIndex(ColumnMask mask) const;
  // Lays every index out again so that each key's rows are contiguous (as
  // EnsureIndex does for the rows present when it runs). Lookups then read
  // one array instead of a chain of links scattered over memory; call it
  // once a relation will mostly be read (FrameSession: after Materialize).
  void Freeze();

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
  // Start of the row-major tuple array (owned by impl_), refreshed whenever
  // it may move, so that Row() is inline: the engine reads a row per match.
  const Word* rows_ = nullptr;
  // Iteration primitive used by Lookup: the index for a mask (throws
  // Error(kRuntime) when EnsureIndex was not called), the newest row of key's
  // chain, the next older row of the same key. Row ids are re-read on every
  // step, so fn may insert into this relation while a lookup runs (the new
  // rows are not visited).
  static constexpr uint32_t kNone = 0xffffffffu;
  static constexpr int kPrefetchAhead = 3;
  bool InsertHashed(std::span<const Word> tuple, uint64_t hash);
  const Index* IndexFor(ColumnMask mask) const;
  uint32_t FirstMatch(const Index* index, std::span<const Word> key) const;
  static uint32_t NextMatch(const Index* index, uint32_t row);
  // Rows below PackedRows(index) are listed per key in one array (laid out
  // by EnsureIndex / Freeze); PackedRun(index, row) is where `row`, the
  // newest packed row of its key, starts its key's run.
  static uint32_t PackedRows(const Index* index);
  static const uint32_t* PackedRun(const Index* index, uint32_t row);
  void PrefetchRow(uint32_t row) const;
};

template <typename Fn>
void Relation::Lookup(ColumnMask mask, std::span<const Word> key, Fn&& fn) const {
  auto call = [&fn](uint32_t r) -> bool {
    if constexpr (std::is_same_v<decltype(fn(r)), bool>) {
      return fn(r);
    } else {
      fn(r);
      return true;
    }
  };
  if (mask == 0) {
    for (uint32_t r = 0, n = static_cast<uint32_t>(size()); r < n; ++r) {
      if (!call(r)) return;
    }
    return;
  }
  const Index* index = IndexFor(mask);
  uint32_t r = FirstMatch(index, key);
  // Rows added since the index was laid out: a chain, newest first.
  const uint32_t packed = PackedRows(index);
  for (; r != kNone && r >= packed; r = NextMatch(index, r)) {
    if (!call(r)) return;
  }
  if (r == kNone) return;
  // The older rows of the key lie contiguously, newest first, ending in
  // kNone (and the array is padded), so the rows a few steps ahead can be
  // prefetched while fn works on this one.
  for (const uint32_t* p = PackedRun(index, r); *p != kNone; ++p) {
    if (p[kPrefetchAhead] != kNone) PrefetchRow(p[kPrefetchAhead]);
    if (!call(*p)) return;
  }
}

}  // namespace semloc::kb

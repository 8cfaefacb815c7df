// StaticIndex: a read-only lookup table over the rows a relation holds at
// one moment, grouped by the values of its bound columns (a ColumnMask), for
// the frame-scoped evaluation (frame_session.h). Static relations do not
// change during frames, so their lookups need none of what kb::Relation's
// index supports (inserts, truncation) and can read fewer cache lines.
//
// Contract:
//  - Built once from rows [0, relation.size()); later changes to the
//    relation are not seen: size() tells how many rows it covers, and the
//    owner (Engine::FreezeStatic) uses it only while the relation still has
//    exactly that many rows.
//  - Lookup(key, fn) calls fn(row, words) for every row whose bound columns
//    equal `key` (the bound columns' values in column order, as
//    kb::Relation::Lookup takes them), newest row first as
//    kb::Relation::Lookup does, so that evaluation derives tuples in the same
//    order either way; `words` are the row's arity() values. fn returns void,
//    or bool false to stop early. mask 0 (no column bound) is not indexed.
//  - Layout, and why it is faster: a probe reads a one-bit-per-key filter
//    (absent keys, most of the frame rules' lookups, stop there), one
//    16-byte slot, then one contiguous run holding the key's rows with their
//    values. A hit costs two dependent cache misses where a kb::Relation
//    index costs four (slot, next link, packed run, the row itself), which is
//    what made frames slower as the static database outgrew the caches.
//  - Memory: (1 + arity) 8-byte words per row, 16 bytes per distinct key at
//    a load factor of at most 1/2, and the filter (4 bits per slot).
//  - MoveTablesTo(storage) moves the three tables into memory the caller
//    provides (Bytes() bytes, kept unchanged while the index lives), so that
//    Engine::FreezeStatic can put every static index of a program into one
//    block backed by huge pages (kb/large_array.h): a frame whose caches and
//    TLB another process has just evicted then pays one TLB miss per 2 MiB
//    instead of one per 4 KiB page it reads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "kb/relation.h"
#include "kb/value.h"

namespace semloc::rules {

class StaticIndex {
 public:
  StaticIndex(const kb::Relation& relation, kb::ColumnMask mask);
  StaticIndex(StaticIndex&&) noexcept = default;
  StaticIndex& operator=(StaticIndex&&) noexcept = default;
  StaticIndex(const StaticIndex&) = delete;
  StaticIndex& operator=(const StaticIndex&) = delete;

  kb::ColumnMask mask() const { return mask_; }
  size_t arity() const { return arity_; }
  size_t size() const { return rows_; }  // rows covered
  size_t keys() const { return keys_; }  // distinct keys
  // Bytes of the tables (each rounded up to 64), what MoveTablesTo needs.
  size_t Bytes() const;
  // Copies the tables to `storage` (Bytes() bytes, 8-byte aligned, alive and
  // unchanged for the rest of this index's life) and frees its own copies.
  void MoveTablesTo(std::byte* storage);

  template <typename Fn>
  void Lookup(std::span<const kb::Word> key, Fn&& fn) const;

 private:
  struct Slot {
    uint64_t run = 0;    // offset of the key's run in runs_
    uint32_t hash = 0;   // low 32 bits of the key's hash
    uint32_t count = 0;  // rows of the key; 0: the slot is empty
  };
  // The slot of `key`, or nullptr when no row has it.
  const Slot* Find(std::span<const kb::Word> key) const;
  uint64_t HashKey(const kb::Word* key) const;
  uint32_t FilterBit(uint32_t hash) const { return (hash * 0x9e3779b1u) >> filter_shift_; }

  kb::ColumnMask mask_;
  std::vector<uint32_t> columns_;  // bound columns, ascending
  size_t arity_;
  size_t rows_ = 0;
  size_t keys_ = 0;
  // The tables: in the vectors below until MoveTablesTo, then in its storage.
  const Slot* slots_ = nullptr;  // open addressing, linear probing, power of two
  size_t slot_count_ = 0;
  const kb::Word* runs_ = nullptr;  // per key: count x (row id, arity values), newest first
  size_t run_words_ = 0;
  const uint64_t* filter_ = nullptr;
  size_t filter_words_ = 0;
  int filter_shift_ = 0;
  std::vector<Slot> own_slots_;
  std::vector<kb::Word> own_runs_;
  std::vector<uint64_t> own_filter_;
};

template <typename Fn>
void StaticIndex::Lookup(std::span<const kb::Word> key, Fn&& fn) const {
  const Slot* slot = Find(key);
  if (slot == nullptr) return;
  const size_t stride = 1 + arity_;
  const kb::Word* entry = runs_ + slot->run;
  for (uint32_t i = 0; i < slot->count; ++i, entry += stride) {
    const auto row = static_cast<uint32_t>(entry[0]);
    if constexpr (std::is_same_v<decltype(fn(row, entry + 1)), bool>) {
      if (!fn(row, entry + 1)) return;
    } else {
      fn(row, entry + 1);
    }
  }
}

}  // namespace semloc::rules

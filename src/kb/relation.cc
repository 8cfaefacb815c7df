#include "kb/relation.h"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <new>

#include "common/error.h"
#include "kb/hash.h"
#include "kb/large_array.h"

namespace semloc::kb {
namespace {

// Dedup slots hold a row id in the low kRowBits bits and a 5-bit tag taken
// from the top of the tuple's hash in the high bits, so that most probes that
// hit another tuple's slot are rejected without touching that tuple's words
// (a cache miss). The price is a cap of 2^27 - 1 rows per relation.
constexpr uint32_t kEmptySlot = 0xffffffffu;
constexpr int kRowBits = 27;
constexpr uint32_t kRowMask = (1u << kRowBits) - 1;
constexpr size_t kMaxRows = kRowMask;  // row ids 0 .. kRowMask - 1: no slot equals kEmptySlot
constexpr size_t kMinSlots = 16;
// Tables grow (double) when more than 7/10 of their slots are used.
constexpr bool OverLoaded(size_t used, size_t slots) { return used * 10 > slots * 7; }

// The relation's arrays: big ones are huge-page mappings returned to the
// system when freed (kb/large_array.h).
template <typename T>
using Array = LargeArray<T>;

inline uint32_t TagOf(uint64_t hash) { return static_cast<uint32_t>(hash >> (64 - 5)); }
inline uint32_t MakeSlot(uint64_t hash, uint32_t row) { return (TagOf(hash) << kRowBits) | row; }

// Removes slot i of a linear-probing table by shifting later members of its
// cluster back, so that no tombstones are needed (Knuth's Algorithm R).
template <typename Slot, typename IsEmpty, typename Home>
void EraseSlot(Array<Slot>& slots, size_t i, const Slot& empty, IsEmpty is_empty, Home home) {
  const size_t mask = slots.size() - 1;
  size_t j = i;
  for (;;) {
    j = (j + 1) & mask;
    if (is_empty(slots[j])) break;
    const size_t k = home(slots[j]);
    // Slot j may fill the hole at i unless its home lies cyclically in (i, j].
    const bool stays = i <= j ? (i < k && k <= j) : (i < k || k <= j);
    if (!stays) {
      slots[i] = slots[j];
      i = j;
    }
  }
  slots[i] = empty;
}

}  // namespace

// A secondary index: heads of per-key chains in an open-addressing table
// keyed by the bound columns; next[row] links a row to the next older row of
// the same key (kNone at the oldest).
struct Relation::Index {
  // The first bound column's value lives in the slot, so that a probe of a
  // one-column index never touches the rows (a cache miss) to compare keys.
  struct Slot {
    Word first;     // value of the first bound column
    uint32_t row;   // newest row of this key, kNone when the slot is empty
    uint32_t hash;  // low 32 bits of the key's hash (its home is hash & mask)
  };
  static constexpr Slot kEmpty{0, kNone, 0};
  // Padding after the packed runs, so that Lookup's read-ahead stays inside.
  static constexpr size_t kPadding = 8;
  ColumnMask mask = 0;
  std::vector<uint32_t> columns;  // bound columns, ascending
  Array<Slot> slots;
  size_t used = 0;
  // Per row: for rows >= packed the next older row of the same key (kNone
  // at the oldest); for packed rows their position in packed_rows.
  Array<uint32_t> next;
  uint32_t packed = 0;  // rows [0, packed) are laid out in packed_rows
  // Runs of row ids, one per key, newest first, each ended by kNone.
  Array<uint32_t> packed_rows;
  // A one-bit-per-hash filter of the keys present (4 bits per slot, a few
  // KiB where the slots take a MiB): most lookups of the rule engine find
  // nothing (a neighbouring cell, a joined key that is absent), and the
  // filter answers those without touching the slot table, which for a large
  // static relation is a cache miss. Bits are set for every key added and
  // only cleared when the table is rebuilt, so a vanished key is at worst a
  // false positive.
  std::vector<uint64_t> filter;
  int filter_shift = 0;  // bit index = mixed hash >> filter_shift

  void ResetFilter() {
    const size_t bits = slots.size() * 4;  // a power of two >= 64
    filter.assign(bits / 64, 0);
    filter_shift = 32 - std::countr_zero(bits);
  }
  uint32_t FilterBit(uint32_t hash) const { return (hash * 0x9e3779b1u) >> filter_shift; }
  void AddToFilter(uint32_t hash) {
    const uint32_t b = FilterBit(hash);
    filter[b >> 6] |= uint64_t{1} << (b & 63);
  }
  bool MayHave(uint32_t hash) const {
    const uint32_t b = FilterBit(hash);
    return (filter[b >> 6] >> (b & 63)) & 1;
  }
};

struct Relation::Impl {
  size_t arity = 0;
  size_t size = 0;
  Array<Word> data;       // row-major, arity words per row
  Array<uint32_t> dedup;  // tagged row ids, kEmptySlot when free
  std::vector<std::unique_ptr<Index>> indexes;

  const Word* RowPtr(uint32_t row) const { return data.data() + size_t{row} * arity; }

  bool RowEquals(uint32_t row, std::span<const Word> tuple) const {
    const Word* r = RowPtr(row);
    for (size_t c = 0; c < arity; ++c) {
      if (r[c] != tuple[c]) return false;
    }
    return true;
  }

  // Slot of `tuple` in the dedup table, or of the free slot where it belongs.
  size_t FindDedupSlot(std::span<const Word> tuple, uint64_t hash) const {
    const size_t mask = dedup.size() - 1;
    const uint32_t tag = TagOf(hash);
    for (size_t pos = hash & mask;; pos = (pos + 1) & mask) {
      const uint32_t s = dedup[pos];
      if (s == kEmptySlot) return pos;
      if ((s >> kRowBits) == tag && RowEquals(s & kRowMask, tuple)) return pos;
    }
  }

  void RebuildDedup(size_t slot_count) {
    dedup.assign(slot_count, kEmptySlot);
    const size_t mask = slot_count - 1;
    // In chunks: hash and prefetch the home slots, then place the rows, so
    // that the random accesses of a chunk overlap.
    constexpr uint32_t kChunk = 32;
    uint64_t hashes[kChunk];
    for (uint32_t begin = 0; begin < size; begin += kChunk) {
      const uint32_t n = std::min<uint32_t>(kChunk, static_cast<uint32_t>(size) - begin);
      for (uint32_t i = 0; i < n; ++i) {
        hashes[i] = HashWords({RowPtr(begin + i), arity});
        __builtin_prefetch(&dedup[hashes[i] & mask]);
      }
      for (uint32_t i = 0; i < n; ++i) {
        size_t pos = hashes[i] & mask;
        while (dedup[pos] != kEmptySlot) pos = (pos + 1) & mask;
        dedup[pos] = MakeSlot(hashes[i], begin + i);
      }
    }
  }

  // Whether the key of `slot` equals the bound columns of `row` (the first
  // bound column is already known to match).
  bool RestOfKeyEquals(const Index& ix, uint32_t slot_row, const Word* row) const {
    if (ix.columns.size() == 1) return true;
    const Word* r = RowPtr(slot_row);
    for (size_t i = 1; i < ix.columns.size(); ++i) {
      if (r[ix.columns[i]] != row[ix.columns[i]]) return false;
    }
    return true;
  }

  // Links row `row` (already stored) into index `ix` as the newest of its key.
  void IndexRow(Index& ix, uint32_t row) {
    const Word* words = RowPtr(row);
    const auto hash = static_cast<uint32_t>(HashColumns(words, ix.columns));
    const size_t mask = ix.slots.size() - 1;
    for (size_t pos = hash & mask;; pos = (pos + 1) & mask) {
      Index::Slot& s = ix.slots[pos];
      if (s.row == kNone) {
        s = {words[ix.columns[0]], row, hash};
        ix.next[row] = kNone;
        ix.AddToFilter(hash);
        if (OverLoaded(++ix.used, ix.slots.size())) GrowIndex(ix);
        return;
      }
      if (s.hash == hash && s.first == words[ix.columns[0]] && RestOfKeyEquals(ix, s.row, words)) {
        ix.next[row] = s.row;
        s.row = row;
        return;
      }
    }
  }

  // Lays out `ix` for rows [0, size): every key's rows in one run of
  // packed_rows, newest first, so lookups read them in sequence.
  void BuildIndex(Index& ix) const {
    size_t slot_count = kMinSlots;
    while (OverLoaded(size, slot_count)) slot_count *= 2;
    ix.slots.assign(slot_count, Index::kEmpty);
    ix.ResetFilter();
    ix.used = 0;
    ix.next.assign(size, kNone);
    const size_t mask = slot_count - 1;
    std::vector<uint32_t> slot_of(size);
    std::vector<uint32_t> run(slot_count, 0);  // first rows per slot, then run positions
    for (uint32_t r = 0; r < size; ++r) {
      const Word* words = RowPtr(r);
      const auto hash = static_cast<uint32_t>(HashColumns(words, ix.columns));
      size_t pos = hash & mask;
      for (;; pos = (pos + 1) & mask) {
        Index::Slot& s = ix.slots[pos];
        if (s.row == kNone) {
          s = {words[ix.columns[0]], r, hash};
          ix.AddToFilter(hash);
          ++ix.used;
          break;
        }
        if (s.hash == hash && s.first == words[ix.columns[0]] &&
            RestOfKeyEquals(ix, s.row, words)) {
          s.row = r;
          break;
        }
      }
      slot_of[r] = static_cast<uint32_t>(pos);
      ++run[pos];
    }
    size_t total = 0;
    for (uint32_t& n : run) {
      const size_t count = n;
      n = static_cast<uint32_t>(total);
      if (count > 0) total += count + 1;  // the run and its kNone
    }
    ix.packed_rows.assign(total + Index::kPadding, kNone);
    for (uint32_t r = static_cast<uint32_t>(size); r-- > 0;) {
      const uint32_t at = run[slot_of[r]]++;
      ix.packed_rows[at] = r;
      ix.next[r] = at;
    }
    ix.packed = static_cast<uint32_t>(size);
  }

  static void GrowIndex(Index& ix) {
    Array<Index::Slot> old = std::move(ix.slots);
    ix.slots.assign(old.size() * 2, Index::kEmpty);
    ix.ResetFilter();
    const size_t mask = ix.slots.size() - 1;
    for (const Index::Slot& s : old) {
      if (s.row == kNone) continue;
      ix.AddToFilter(s.hash);
      size_t pos = s.hash & mask;
      while (ix.slots[pos].row != kNone) pos = (pos + 1) & mask;
      ix.slots[pos] = s;
    }
  }

  // Unlinks the newest row `row` from `ix`: it is the head of its key's chain.
  void UnindexNewest(Index& ix, uint32_t row) {
    const auto hash = static_cast<uint32_t>(HashColumns(RowPtr(row), ix.columns));
    const size_t mask = ix.slots.size() - 1;
    size_t pos = hash & mask;
    while (ix.slots[pos].row != row) pos = (pos + 1) & mask;
    if (ix.next[row] != kNone) {
      ix.slots[pos].row = ix.next[row];
      return;
    }
    EraseSlot(
        ix.slots, pos, Index::kEmpty, [](const Index::Slot& s) { return s.row == kNone; },
        [mask](const Index::Slot& s) { return s.hash & mask; });
    --ix.used;
  }

  void UndedupNewest(uint32_t row) {
    const size_t mask = dedup.size() - 1;
    size_t pos = HashWords({RowPtr(row), arity}) & mask;
    while ((dedup[pos] & kRowMask) != row) pos = (pos + 1) & mask;
    EraseSlot(
        dedup, pos, kEmptySlot, [](uint32_t s) { return s == kEmptySlot; },
        [this, mask](uint32_t s) {
          return HashWords({RowPtr(s & kRowMask), arity}) & mask;
        });
  }
};

Relation::Relation(std::string name, std::vector<ColumnType> types,
                   std::vector<std::string> attribute_names)
    : name_(std::move(name)),
      types_(std::move(types)),
      attribute_names_(std::move(attribute_names)),
      impl_(std::make_unique<Impl>()) {
  if (types_.size() > 32) {
    ThrowInput("relation '" + name_ + "' has " + std::to_string(types_.size()) +
               " columns; at most 32 are supported");
  }
  if (attribute_names_.empty()) {
    for (size_t i = 0; i < types_.size(); ++i) attribute_names_.push_back("a" + std::to_string(i));
  } else if (attribute_names_.size() != types_.size()) {
    ThrowInput("relation '" + name_ + "' has " + std::to_string(types_.size()) + " columns but " +
               std::to_string(attribute_names_.size()) + " attribute names");
  }
  for (size_t i = 0; i < attribute_names_.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (attribute_names_[i] == attribute_names_[j]) {
        ThrowInput("relation '" + name_ + "' names two attributes '" + attribute_names_[i] + "'");
      }
    }
  }
  impl_->arity = types_.size();
  impl_->dedup.assign(kMinSlots, kEmptySlot);
}

Relation::Relation(Relation&&) noexcept = default;
Relation& Relation::operator=(Relation&&) noexcept = default;
Relation::~Relation() = default;

size_t Relation::size() const { return impl_->size; }

bool Relation::Insert(std::span<const Word> tuple) {
  Impl& m = *impl_;
  if (tuple.size() != m.arity) {
    ThrowInput("relation '" + name_ + "' has arity " + std::to_string(m.arity) +
               ", got a tuple of " + std::to_string(tuple.size()) + " values");
  }
  return InsertHashed(tuple, HashWords(tuple));
}

bool Relation::InsertHashed(std::span<const Word> tuple, uint64_t hash) {
  Impl& m = *impl_;
  const size_t pos = m.FindDedupSlot(tuple, hash);
  if (m.dedup[pos] != kEmptySlot) return false;
  if (m.size >= kMaxRows) {
    ThrowLimit("relation '" + name_ + "' is full (" + std::to_string(kMaxRows) + " tuples)");
  }
  const auto row = static_cast<uint32_t>(m.size);
  m.data.insert(m.data.end(), tuple.begin(), tuple.end());
  rows_ = m.data.data();
  ++m.size;
  m.dedup[pos] = MakeSlot(hash, row);
  if (OverLoaded(m.size, m.dedup.size())) m.RebuildDedup(m.dedup.size() * 2);
  for (auto& ix : m.indexes) {
    ix->next.push_back(kNone);
    m.IndexRow(*ix, row);
  }
  return true;
}

void Relation::InsertBatch(std::span<const Word> tuples, size_t count, bool* is_new) {
  Impl& m = *impl_;
  if (tuples.size() != count * m.arity) {
    ThrowInput("relation '" + name_ + "': a batch of " + std::to_string(count) + " tuples of " +
               std::to_string(m.arity) + " values has " + std::to_string(tuples.size()) +
               " values");
  }
  constexpr size_t kChunk = 32;
  uint64_t hashes[kChunk];
  for (size_t begin = 0; begin < count; begin += kChunk) {
    const size_t n = std::min(kChunk, count - begin);
    const Word* first = tuples.data() + begin * m.arity;
    // Pass 1: hash and prefetch each home slot.
    size_t mask = m.dedup.size() - 1;
    for (size_t i = 0; i < n; ++i) {
      hashes[i] = HashWords({first + i * m.arity, m.arity});
      __builtin_prefetch(&m.dedup[hashes[i] & mask]);
    }
    // Pass 2: where the home slot's tag matches, the comparison will read
    // that row: prefetch it too (duplicates are most of a join's output).
    for (size_t i = 0; i < n; ++i) {
      const uint32_t s = m.dedup[hashes[i] & mask];
      if (s != kEmptySlot && (s >> kRowBits) == TagOf(hashes[i])) {
        __builtin_prefetch(m.RowPtr(s & kRowMask));
      }
    }
    // Pass 3: the inserts, in order.
    for (size_t i = 0; i < n; ++i) {
      const std::span<const Word> tuple(first + i * m.arity, m.arity);
      is_new[begin + i] = InsertHashed(tuple, hashes[i]);
    }
  }
}

bool Relation::Contains(std::span<const Word> tuple) const {
  if (tuple.size() != impl_->arity) return false;
  return impl_->dedup[impl_->FindDedupSlot(tuple, HashWords(tuple))] != kEmptySlot;
}

void Relation::Truncate(size_t n) {
  Impl& m = *impl_;
  if (n >= m.size) return;
  if (n == 0) {
    // Everything goes: clearing the tables is cheaper than unlinking rows.
    std::fill(m.dedup.begin(), m.dedup.end(), kEmptySlot);
    for (auto& ix : m.indexes) {
      std::fill(ix->slots.begin(), ix->slots.end(), Index::kEmpty);
      std::fill(ix->filter.begin(), ix->filter.end(), 0);
      ix->used = 0;
      ix->next.clear();
      ix->packed = 0;
      ix->packed_rows.assign(Index::kPadding, kNone);
    }
  } else {
    for (size_t r = m.size; r-- > n;) {
      const auto row = static_cast<uint32_t>(r);
      m.UndedupNewest(row);
      for (auto& ix : m.indexes) {
        if (ix->packed <= n) m.UnindexNewest(*ix, row);
      }
    }
    for (auto& ix : m.indexes) ix->next.resize(n);
  }
  m.data.resize(n * m.arity);
  rows_ = m.data.data();
  m.size = n;
  // Truncating into an index's packed rows: lay it out again.
  for (auto& ix : m.indexes) {
    if (ix->packed > n) m.BuildIndex(*ix);
  }
}

void Relation::Freeze() {
  for (auto& ix : impl_->indexes) {
    if (ix->packed < impl_->size) impl_->BuildIndex(*ix);
  }
}

void Relation::EnsureIndex(ColumnMask mask) {
  if (mask == 0 || HasIndex(mask)) return;
  if (impl_->arity < 32 && (mask >> impl_->arity) != 0) {
    ThrowRuntime("index mask " + std::to_string(mask) + " names columns beyond the arity " +
                 std::to_string(impl_->arity) + " of relation '" + name_ + "'");
  }
  auto ix = std::make_unique<Index>();
  ix->mask = mask;
  for (uint32_t c = 0; c < impl_->arity; ++c) {
    if (mask & (1u << c)) ix->columns.push_back(c);
  }
  impl_->BuildIndex(*ix);
  impl_->indexes.push_back(std::move(ix));
}

bool Relation::HasIndex(ColumnMask mask) const {
  if (mask == 0) return true;
  return std::any_of(impl_->indexes.begin(), impl_->indexes.end(),
                     [mask](const auto& ix) { return ix->mask == mask; });
}

const Relation::Index* Relation::IndexFor(ColumnMask mask) const {
  for (const auto& ix : impl_->indexes) {
    if (ix->mask == mask) return ix.get();
  }
  ThrowRuntime("relation '" + name_ + "' has no index for column mask " + std::to_string(mask) +
               "; call EnsureIndex first");
}

uint32_t Relation::FirstMatch(const Index* index, std::span<const Word> key) const {
  if (key.size() != index->columns.size()) {
    ThrowRuntime("lookup on relation '" + name_ + "' with " + std::to_string(key.size()) +
                 " key values for " + std::to_string(index->columns.size()) + " bound columns");
  }
  const auto hash = static_cast<uint32_t>(HashWords(key));
  if (!index->MayHave(hash)) return kNone;
  const size_t mask = index->slots.size() - 1;
  for (size_t pos = hash & mask;; pos = (pos + 1) & mask) {
    const Index::Slot& s = index->slots[pos];
    if (s.row == kNone) return kNone;
    if (s.hash != hash || s.first != key[0]) continue;
    if (key.size() == 1) return s.row;
    const Word* row = impl_->RowPtr(s.row);
    bool equal = true;
    for (size_t i = 1; i < key.size(); ++i) {
      if (row[index->columns[i]] != key[i]) {
        equal = false;
        break;
      }
    }
    if (equal) return s.row;
  }
}

uint32_t Relation::NextMatch(const Index* index, uint32_t row) { return index->next[row]; }

uint32_t Relation::PackedRows(const Index* index) { return index->packed; }

const uint32_t* Relation::PackedRun(const Index* index, uint32_t row) {
  return index->packed_rows.data() + index->next[row];
}

void Relation::PrefetchRow(uint32_t row) const { __builtin_prefetch(impl_->RowPtr(row)); }

size_t Relation::PayloadBytes() const {
  return impl_->data.capacity() * sizeof(Word) + impl_->dedup.capacity() * sizeof(uint32_t);
}

size_t Relation::IndexBytes() const {
  size_t bytes = 0;
  for (const auto& ix : impl_->indexes) {
    bytes += ix->slots.capacity() * sizeof(Index::Slot) + ix->next.capacity() * sizeof(uint32_t) +
             ix->packed_rows.capacity() * sizeof(uint32_t) +
             ix->filter.capacity() * sizeof(uint64_t);
  }
  return bytes;
}

void Relation::Reserve(size_t rows) {
  Impl& m = *impl_;
  m.data.reserve(rows * m.arity);
  rows_ = m.data.data();
  size_t slots = m.dedup.size();
  while (OverLoaded(rows, slots)) slots *= 2;
  if (slots != m.dedup.size()) m.RebuildDedup(slots);
  for (auto& ix : m.indexes) ix->next.reserve(rows);
}

}  // namespace semloc::kb

#include "kb/relation.h"

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <new>

#include "common/error.h"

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

// Allocator of the relation's arrays. Tables of a few megabytes are probed
// at random, so with 4 KiB pages nearly every probe also misses the TLB;
// allocations of 2 MiB and more are therefore 2 MiB aligned and marked for
// transparent huge pages (a hint the kernel may ignore).
template <typename T>
struct LargeArrayAllocator {
  using value_type = T;
  static constexpr size_t kHugePage = size_t{2} << 20;
  LargeArrayAllocator() = default;
  template <typename U>
  LargeArrayAllocator(const LargeArrayAllocator<U>&) {}  // NOLINT: allocators convert implicitly
  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return std::allocator<T>().allocate(n);
    const size_t rounded = (bytes + kHugePage - 1) & ~(kHugePage - 1);
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
    madvise(p, rounded, MADV_HUGEPAGE);
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHugePage) {
      std::allocator<T>().deallocate(p, n);
    } else {
      std::free(p);
    }
  }
  friend bool operator==(const LargeArrayAllocator&, const LargeArrayAllocator&) { return true; }
};
template <typename T>
using Array = std::vector<T, LargeArrayAllocator<T>>;

// Murmur3's 64-bit finalizer: a bijection with full avalanche.
inline uint64_t Finalize(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}
constexpr uint64_t kHashSeed = 0x243f6a8885a308d3ULL;
// Folds one word into a running hash; cheap per word, the finalizer mixes.
inline uint64_t HashStep(uint64_t h, Word w) {
  h = (h ^ w) * 0x9e3779b97f4a7c15ULL;
  return h ^ (h >> 29);
}

inline uint64_t HashWords(std::span<const Word> words) {
  uint64_t h = kHashSeed;
  for (Word w : words) h = HashStep(h, w);
  return Finalize(h);
}

// Same value as HashWords of the row's columns listed in `columns`.
inline uint64_t HashColumns(const Word* row, const std::vector<uint32_t>& columns) {
  uint64_t h = kHashSeed;
  for (uint32_t c : columns) h = HashStep(h, row[c]);
  return Finalize(h);
}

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
  ColumnMask mask = 0;
  std::vector<uint32_t> columns;  // bound columns, ascending
  Array<Slot> slots;
  size_t used = 0;
  Array<uint32_t> next;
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
    for (uint32_t r = 0; r < size; ++r) {
      const uint64_t h = HashWords({RowPtr(r), arity});
      size_t pos = h & mask;
      while (dedup[pos] != kEmptySlot) pos = (pos + 1) & mask;
      dedup[pos] = MakeSlot(h, r);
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

  static void GrowIndex(Index& ix) {
    Array<Index::Slot> old = std::move(ix.slots);
    ix.slots.assign(old.size() * 2, Index::kEmpty);
    const size_t mask = ix.slots.size() - 1;
    for (const Index::Slot& s : old) {
      if (s.row == kNone) continue;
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
  const uint64_t hash = HashWords(tuple);
  const size_t pos = m.FindDedupSlot(tuple, hash);
  if (m.dedup[pos] != kEmptySlot) return false;
  if (m.size >= kMaxRows) {
    ThrowLimit("relation '" + name_ + "' is full (" + std::to_string(kMaxRows) + " tuples)");
  }
  const auto row = static_cast<uint32_t>(m.size);
  m.data.insert(m.data.end(), tuple.begin(), tuple.end());
  ++m.size;
  m.dedup[pos] = MakeSlot(hash, row);
  if (OverLoaded(m.size, m.dedup.size())) m.RebuildDedup(m.dedup.size() * 2);
  for (auto& ix : m.indexes) {
    ix->next.push_back(kNone);
    m.IndexRow(*ix, row);
  }
  return true;
}

bool Relation::Contains(std::span<const Word> tuple) const {
  if (tuple.size() != impl_->arity) return false;
  return impl_->dedup[impl_->FindDedupSlot(tuple, HashWords(tuple))] != kEmptySlot;
}

std::span<const Word> Relation::Row(uint32_t row) const {
  return {impl_->RowPtr(row), impl_->arity};
}

void Relation::Truncate(size_t n) {
  Impl& m = *impl_;
  if (n >= m.size) return;
  if (n == 0) {
    // Everything goes: clearing the tables is cheaper than unlinking rows.
    std::fill(m.dedup.begin(), m.dedup.end(), kEmptySlot);
    for (auto& ix : m.indexes) {
      std::fill(ix->slots.begin(), ix->slots.end(), Index::kEmpty);
      ix->used = 0;
      ix->next.clear();
    }
  } else {
    for (size_t r = m.size; r-- > n;) {
      const auto row = static_cast<uint32_t>(r);
      m.UndedupNewest(row);
      for (auto& ix : m.indexes) m.UnindexNewest(*ix, row);
    }
    for (auto& ix : m.indexes) ix->next.resize(n);
  }
  m.data.resize(n * m.arity);
  m.size = n;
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
  size_t slots = kMinSlots;
  while (OverLoaded(impl_->size, slots)) slots *= 2;
  ix->slots.assign(slots, Index::kEmpty);
  ix->next.assign(impl_->size, kNone);
  // Oldest first, so that each chain ends up newest first.
  for (uint32_t r = 0; r < impl_->size; ++r) impl_->IndexRow(*ix, r);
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

size_t Relation::PayloadBytes() const {
  return impl_->data.capacity() * sizeof(Word) + impl_->dedup.capacity() * sizeof(uint32_t);
}

size_t Relation::IndexBytes() const {
  size_t bytes = 0;
  for (const auto& ix : impl_->indexes) {
    bytes += ix->slots.capacity() * sizeof(Index::Slot) + ix->next.capacity() * sizeof(uint32_t);
  }
  return bytes;
}

void Relation::Reserve(size_t rows) {
  Impl& m = *impl_;
  m.data.reserve(rows * m.arity);
  size_t slots = m.dedup.size();
  while (OverLoaded(rows, slots)) slots *= 2;
  if (slots != m.dedup.size()) m.RebuildDedup(slots);
  for (auto& ix : m.indexes) ix->next.reserve(rows);
}

}  // namespace semloc::kb

#include "rules/static_index.h"

#include <bit>
#include <cstring>
#include <string>
#include <type_traits>

#include "common/error.h"
#include "kb/hash.h"

namespace semloc::rules {
namespace {

using kb::Word;

constexpr uint32_t kNoGroup = 0xffffffffu;

size_t RoundUp64(size_t bytes) { return (bytes + 63) & ~size_t{63}; }

size_t PowerOfTwoAtLeast(size_t n) { return std::bit_ceil(std::max<size_t>(n, 16)); }

}  // namespace

// kb::HashWords (kb/hash.h): full avalanche, so the low bits pick the slot
// and the product's top bits the filter bit.
uint64_t StaticIndex::HashKey(const Word* key) const {
  return kb::HashWords({key, columns_.size()});
}

StaticIndex::StaticIndex(const kb::Relation& relation, kb::ColumnMask mask)
    : mask_(mask), arity_(relation.arity()), rows_(relation.size()) {
  if (mask == 0 || (arity_ < 32 && (mask >> arity_) != 0)) {
    ThrowRuntime("relation '" + relation.name() + "': no static index for column mask " +
                 std::to_string(mask));
  }
  for (uint32_t c = 0; c < arity_; ++c) {
    if ((mask >> c) & 1) columns_.push_back(c);
  }
  const size_t k = columns_.size();
  auto key_of = [&](uint32_t row, Word* key) {
    std::span<const Word> t = relation.Row(row);
    for (size_t i = 0; i < k; ++i) key[i] = t[columns_[i]];
  };
  auto same_key = [&](uint32_t a, uint32_t b) {
    std::span<const Word> ta = relation.Row(a), tb = relation.Row(b);
    for (uint32_t c : columns_) {
      if (ta[c] != tb[c]) return false;
    }
    return true;
  };

  // Pass 1: the key group of every row, through a scratch table of groups'
  // first rows (load <= 1/2).
  std::vector<uint32_t> group_of(rows_);
  std::vector<uint32_t> group_row, group_count;
  std::vector<uint64_t> group_hash;
  {
    const size_t scratch_size = PowerOfTwoAtLeast(2 * rows_);
    const size_t scratch_mask = scratch_size - 1;
    std::vector<uint32_t> scratch(scratch_size, kNoGroup);
    Word key[32];
    for (uint32_t r = 0; r < rows_; ++r) {
      key_of(r, key);
      const uint64_t h = HashKey(key);
      size_t pos = h & scratch_mask;
      for (;; pos = (pos + 1) & scratch_mask) {
        const uint32_t g = scratch[pos];
        if (g == kNoGroup) {
          scratch[pos] = static_cast<uint32_t>(group_row.size());
          group_of[r] = scratch[pos];
          group_row.push_back(r);
          group_hash.push_back(h);
          group_count.push_back(1);
          break;
        }
        if (group_hash[g] == h && same_key(group_row[g], r)) {
          group_of[r] = g;
          ++group_count[g];
          break;
        }
      }
    }
  }
  keys_ = group_row.size();

  // Pass 2: runs laid out group by group, each filled newest row first.
  const size_t stride = 1 + arity_;
  std::vector<uint64_t> cursor(keys_);
  uint64_t offset = 0;
  for (size_t g = 0; g < keys_; ++g) {
    cursor[g] = offset;
    offset += uint64_t{group_count[g]} * stride;
  }
  own_runs_.resize(offset);
  for (uint32_t r = static_cast<uint32_t>(rows_); r-- > 0;) {
    Word* entry = own_runs_.data() + cursor[group_of[r]];
    cursor[group_of[r]] += stride;
    entry[0] = r;
    std::span<const Word> t = relation.Row(r);
    for (size_t c = 0; c < arity_; ++c) entry[1 + c] = t[c];
  }

  // Pass 3: the slot table and the filter.
  own_slots_.assign(PowerOfTwoAtLeast(2 * keys_), Slot{});
  const size_t slot_mask = own_slots_.size() - 1;
  const size_t bits = own_slots_.size() * 4;
  own_filter_.assign(bits / 64, 0);
  filter_shift_ = 32 - std::countr_zero(bits);
  offset = 0;
  for (size_t g = 0; g < keys_; ++g) {
    const auto hash = static_cast<uint32_t>(group_hash[g]);
    size_t pos = hash & slot_mask;
    while (own_slots_[pos].count != 0) pos = (pos + 1) & slot_mask;
    own_slots_[pos] = Slot{offset, hash, group_count[g]};
    offset += uint64_t{group_count[g]} * stride;
    const uint32_t b = FilterBit(hash);
    own_filter_[b >> 6] |= uint64_t{1} << (b & 63);
  }
  slots_ = own_slots_.data(), slot_count_ = own_slots_.size();
  runs_ = own_runs_.data(), run_words_ = own_runs_.size();
  filter_ = own_filter_.data(), filter_words_ = own_filter_.size();
}

const StaticIndex::Slot* StaticIndex::Find(std::span<const Word> key) const {
  if (key.size() != columns_.size()) {
    ThrowRuntime("static index lookup with " + std::to_string(key.size()) + " key values for " +
                 std::to_string(columns_.size()) + " bound columns");
  }
  const auto hash = static_cast<uint32_t>(HashKey(key.data()));
  const uint32_t b = FilterBit(hash);
  if (((filter_[b >> 6] >> (b & 63)) & 1) == 0) return nullptr;
  const size_t slot_mask = slot_count_ - 1;
  for (size_t pos = hash & slot_mask;; pos = (pos + 1) & slot_mask) {
    const Slot& s = slots_[pos];
    if (s.count == 0) return nullptr;
    if (s.hash != hash) continue;
    // The run's first row holds the key; comparing there reads the cache
    // line the lookup reads next anyway.
    const Word* row = runs_ + s.run + 1;
    bool equal = true;
    for (size_t i = 0; i < columns_.size(); ++i) equal &= row[columns_[i]] == key[i];
    if (equal) return &s;
  }
}

size_t StaticIndex::Bytes() const {
  return RoundUp64(slot_count_ * sizeof(Slot)) + RoundUp64(run_words_ * sizeof(Word)) +
         RoundUp64(filter_words_ * sizeof(uint64_t));
}

void StaticIndex::MoveTablesTo(std::byte* storage) {
  auto place = [&storage](const auto* table, size_t count) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(table)>>;
    if (count > 0) std::memcpy(storage, table, count * sizeof(T));
    const auto* moved = reinterpret_cast<const T*>(storage);
    storage += RoundUp64(count * sizeof(T));
    return moved;
  };
  slots_ = place(slots_, slot_count_);
  runs_ = place(runs_, run_words_);
  filter_ = place(filter_, filter_words_);
  own_slots_ = {};
  own_runs_ = {};
  own_filter_ = {};
}

}  // namespace semloc::rules

// SymbolTable: interns symbol text to dense 32-bit ids (0, 1, 2, ...).
//
// Ids are assigned in first-seen order and stay valid until Truncate()
// forgets them (after which an id may be given to another text), so a table
// rebuilt by interning the same texts in the same order gives the same ids
// (persistence relies on this). Text is any UTF-8 byte
// string, including the empty string. Not thread-safe for writers.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace semloc::kb {

class SymbolTable {
 public:
  SymbolTable() = default;
  SymbolTable(const SymbolTable&) = delete;
  SymbolTable& operator=(const SymbolTable&) = delete;

  // Returns the id of `text`, adding it if new.
  uint32_t Intern(std::string_view text);
  // The id of `text` if it was interned.
  std::optional<uint32_t> Find(std::string_view text) const;
  // The text of `id`; id must be < size().
  std::string_view Text(uint32_t id) const;
  size_t size() const;
  // Forgets every symbol whose id is >= `size` (no-op when size >= size()):
  // how a read-only query returns what it interned (rules::KnowledgeBase).
  void Truncate(size_t size);
  // Bytes of symbol text held (the sum of the texts' lengths).
  size_t text_bytes() const { return text_bytes_; }

 private:
  // Strings live in a deque-like list of blocks so that string_views into
  // them stay valid while the table grows.
  std::vector<std::unique_ptr<std::string>> texts_;
  std::unordered_map<std::string_view, uint32_t> ids_;
  size_t text_bytes_ = 0;
};

}  // namespace semloc::kb

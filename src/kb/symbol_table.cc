#include "kb/symbol_table.h"

#include "common/error.h"

namespace semloc::kb {

uint32_t SymbolTable::Intern(std::string_view text) {
  if (auto it = ids_.find(text); it != ids_.end()) return it->second;
  if (texts_.size() >= 0xffffffffu) ThrowLimit("the symbol table is full (2^32 - 1 symbols)");
  const auto id = static_cast<uint32_t>(texts_.size());
  texts_.push_back(std::make_unique<std::string>(text));
  text_bytes_ += text.size();
  ids_.emplace(std::string_view(*texts_.back()), id);
  return id;
}

std::optional<uint32_t> SymbolTable::Find(std::string_view text) const {
  if (auto it = ids_.find(text); it != ids_.end()) return it->second;
  return std::nullopt;
}

std::string_view SymbolTable::Text(uint32_t id) const { return *texts_[id]; }

size_t SymbolTable::size() const { return texts_.size(); }

void SymbolTable::Truncate(size_t size) {
  while (texts_.size() > size) {
    ids_.erase(std::string_view(*texts_.back()));
    text_bytes_ -= texts_.back()->size();
    texts_.pop_back();
  }
}

}  // namespace semloc::kb

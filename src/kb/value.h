// Value encoding of the fact store.
//
// Every cell of every tuple is one 64-bit Word; the column's ColumnType says
// how to read it: a symbol is the id the SymbolTable gave its text, a number
// is an int64 stored as its two's-complement bits, an unsigned a uint64 as
// itself, a float is an IEEE double
// stored as its bits. Keeping cells untyped and fixed-size makes tuples flat
// arrays of words, so a binary tuple is 16 bytes of payload.
#pragma once

#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace semloc::kb {

using Word = uint64_t;

enum class ColumnType : uint8_t { kSymbol, kNumber, kFloat, kUnsigned };

// "symbol", "number", "float", "unsigned": the names used by the rule language and schema.
std::string_view ColumnTypeName(ColumnType type);
// The name with its article, for messages: "a symbol", "an unsigned".
std::string ColumnTypeWithArticle(ColumnType type);
// The names of `types` joined by ", " ("symbol, float"), as signatures are written.
std::string ColumnTypeNames(const std::vector<ColumnType>& types);
std::optional<ColumnType> ParseColumnType(std::string_view name);

inline Word FromNumber(int64_t v) { return static_cast<Word>(v); }
inline Word FromUnsigned(uint64_t v) { return v; }
inline uint64_t ToUnsigned(Word w) { return w; }
inline int64_t ToNumber(Word w) { return static_cast<int64_t>(w); }
inline Word FromFloat(double v) { return std::bit_cast<Word>(v); }
inline double ToFloat(Word w) { return std::bit_cast<double>(w); }
inline Word FromSymbol(uint32_t id) { return id; }
inline uint32_t ToSymbol(Word w) { return static_cast<uint32_t>(w); }

}  // namespace semloc::kb

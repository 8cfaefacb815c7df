#include "rules/facts_io.h"

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <vector>

#include "common/error.h"
#include "common/text.h"

namespace semloc::rules {

using kb::ColumnType;
using kb::Word;

size_t ParseFacts(std::string_view text, const std::string& file_name, kb::Relation& relation,
                  kb::SymbolTable& symbols, char delimiter) {
  size_t arity = relation.arity();
  const std::vector<ColumnType>& types = relation.types();
  std::vector<Word> tuples;
  std::vector<std::pair<size_t, std::string>> pending_symbols;  // (cell index, text)
  size_t pos = 0, line = 0, lines = 0;
  while (pos < text.size()) {
    ++line;
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view row = text.substr(pos, end - pos);
    pos = end + 1;
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (row.empty()) continue;
    ++lines;
    size_t start = 0;
    for (size_t c = 0; c < arity; ++c) {
      size_t stop = c + 1 < arity ? row.find(delimiter, start) : row.size();
      auto where = [&] {
        return file_name + ":" + std::to_string(line) + ":" + std::to_string(start + 1);
      };
      // A decimal integer cell of column c (a '+' allowed), named `what`.
      auto integer = [&]<typename T>(std::string_view cell, const char* what,
                                     const char* range) -> T {
        T v = 0;
        std::string_view digits = cell;
        if (!digits.empty() && digits[0] == '+') digits.remove_prefix(1);
        auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
        if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size()) {
          ThrowInput(where() + ": '" + std::string(cell) + "' is not " + what + " (attribute " +
                     std::to_string(c + 1) + " of '" + relation.name() + "' is " + what +
                     ")\nhelp: write a decimal integer in the " + range + " range");
        }
        return v;
      };
      if (stop == std::string_view::npos) {
        ThrowInput(
            where() + ": line has " + std::to_string(c + 1) + " column" + (c == 0 ? "" : "s") +
            ", relation '" + relation.name() + "' has " + std::to_string(arity) +
            "\nhelp: separate the columns with " +
            (delimiter == '\t' ? std::string("tabs") : "'" + std::string(1, delimiter) + "'"));
      }
      std::string_view cell = row.substr(start, stop - start);
      if (c + 1 == arity && cell.find(delimiter) != std::string_view::npos &&
          types[c] != ColumnType::kSymbol) {
        ThrowInput(where() + ": line has more than " + std::to_string(arity) +
                   " columns for relation '" + relation.name() + "'");
      }
      switch (types[c]) {
        case ColumnType::kSymbol:
          if (c + 1 == arity && cell.find(delimiter) != std::string_view::npos) {
            ThrowInput(where() + ": line has more than " + std::to_string(arity) +
                       " columns for relation '" + relation.name() + "'");
          }
          pending_symbols.push_back({tuples.size(), std::string(cell)});
          tuples.push_back(0);
          break;
        case ColumnType::kNumber:
          tuples.push_back(kb::FromNumber(integer.operator()<int64_t>(cell, "a number", "int64")));
          break;
        case ColumnType::kUnsigned:
          tuples.push_back(
              kb::FromUnsigned(integer.operator()<uint64_t>(cell, "an unsigned", "0 .. 2^64 - 1")));
          break;
        case ColumnType::kFloat: {
          std::string s(cell);
          char* stop_ptr = nullptr;
          errno = 0;
          double v = s.empty() ? 0 : std::strtod(s.c_str(), &stop_ptr);
          if (s.empty() || stop_ptr != s.c_str() + s.size()) {
            ThrowInput(where() + ": '" + s + "' is not a float (attribute " +
                       std::to_string(c + 1) + " of '" + relation.name() + "' is a float)");
          }
          tuples.push_back(kb::FromFloat(v));
          break;
        }
      }
      start = stop + 1;
    }
  }
  // All lines parsed: only now touch the symbol table and the relation.
  for (auto& [index, s] : pending_symbols) tuples[index] = kb::FromSymbol(symbols.Intern(s));
  if (arity == 0) {
    if (lines > 0) relation.Insert({});
    return lines;
  }
  for (size_t i = 0; i + arity <= tuples.size(); i += arity) {
    relation.Insert(std::span<const Word>(tuples.data() + i, arity));
  }
  return lines;
}

size_t LoadFactsFile(const std::string& path, kb::Relation& relation, kb::SymbolTable& symbols,
                     char delimiter) {
  std::string text = ReadFile(path);
  return ParseFacts(text, path, relation, symbols, delimiter);
}

void FormatCell(Word cell, ColumnType type, const kb::SymbolTable& symbols, std::string& out) {
  char buffer[64];
  switch (type) {
    case ColumnType::kSymbol:
      out += symbols.Text(kb::ToSymbol(cell));
      return;
    case ColumnType::kNumber: {
      auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, kb::ToNumber(cell));
      out.append(buffer, ptr);
      return;
    }
    case ColumnType::kUnsigned: {
      auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, kb::ToUnsigned(cell));
      out.append(buffer, ptr);
      return;
    }
    case ColumnType::kFloat: {
      // As Soufflé's writer: stream default format, max_digits10 digits.
      int n = std::snprintf(buffer, sizeof buffer, "%.17g", kb::ToFloat(cell));
      out.append(buffer, n > 0 ? static_cast<size_t>(n) : 0);
      return;
    }
  }
}

void FormatFacts(const kb::Relation& relation, const kb::SymbolTable& symbols, std::string& out,
                 char delimiter) {
  size_t arity = relation.arity();
  const std::vector<ColumnType>& types = relation.types();
  for (uint32_t r = 0, n = static_cast<uint32_t>(relation.size()); r < n; ++r) {
    std::span<const Word> t = relation.Row(r);
    if (arity == 0) out += "()";  // Soufflé's writer: a true nullary relation is "()"
    for (size_t c = 0; c < arity; ++c) {
      if (c) out += delimiter;
      FormatCell(t[c], types[c], symbols, out);
    }
    out += '\n';
  }
}

std::optional<Word> NumericLiteralCell(const Expr& literal, ColumnType type) {
  if (literal.kind == Expr::Kind::kFloat) {
    if (type == ColumnType::kFloat) return kb::FromFloat(literal.real);
    return std::nullopt;
  }
  if (literal.kind != Expr::Kind::kNumber) return std::nullopt;
  const uint64_t bits = static_cast<uint64_t>(literal.number);
  switch (type) {
    case ColumnType::kNumber:
      if (literal.unsigned_literal) return std::nullopt;
      return kb::FromNumber(literal.number);
    case ColumnType::kUnsigned:
      if (literal.number < 0 && !literal.unsigned_literal) return std::nullopt;
      return kb::FromUnsigned(bits);
    case ColumnType::kFloat:
      return kb::FromFloat(literal.unsigned_literal ? static_cast<double>(bits)
                                                    : static_cast<double>(literal.number));
    case ColumnType::kSymbol:
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace semloc::rules

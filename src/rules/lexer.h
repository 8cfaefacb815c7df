// Lexer: splits rule-language text into tokens with their line and column.
//
// Contract: Tokenize() never throws; a character it cannot read becomes a
// kError token whose text says why, and the parser turns it into a
// diagnostic. Comments (`// ...` to end of line, `/* ... */`) and white space
// are skipped. String literals are returned unescaped (\" \\ \n \t \r).
// Number literals keep their text; the parser converts them (so that
// -9223372036854775808 can be read through the unary minus).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/diagnostic.h"

namespace semloc::rules {

enum class TokenKind {
  kIdentifier,  // letters, digits, _ and ? (not starting with a digit); also `_`
  kDirective,   // `.decl` etc.; text is the word after the dot
  kNumber,      // decimal, 0x hex or 0b binary integer
  kFloat,       // 1.5, 1e3, 2.5e-3
  kString,      // "..." (text unescaped)
  kPunct,       // ( ) , . : ; ! @ { } :- <: = != < <= > >= + - * / % ^ |
  kEnd,
  kError,  // text is the message
};

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string text;
  int line = 1;
  int column = 1;
  size_t offset = 0;  // byte range [offset, end) of the token in the text
  size_t end = 0;
};

std::vector<Token> Tokenize(std::string_view text);

}  // namespace semloc::rules

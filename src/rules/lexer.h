// Lexer: splits rule-language text into tokens with their line and column.
//
// Contract: Tokenize() never throws; a character it cannot read becomes a
// kError token whose text says why, and the parser turns it into a
// diagnostic. Comments (`// ...` to end of line, `/* ... */`) and white space
// are skipped. A line whose first non-blank character is '#' is one
// kPreprocessor token (a backslash at the end of the line continues it), for
// preprocessor.h to read. String literals are returned unescaped (\" \\ \n \t \r).
// Number literals keep their text; the parser converts them (so that
// -9223372036854775808 can be read through the unary minus).
//
// TokenCursor: the read position over Tokenize()'s output that the rule
// parser and the .test file parser (authoring/test_file.h) share. The token
// list always ends with one kEnd token; reading past it keeps returning it.
#pragma once

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

#include "common/diagnostic.h"

namespace semloc::rules {

enum class TokenKind {
  kIdentifier,  // letters, digits, _ and ? (not starting with a digit); also `_`;
                // qualified: a.b (no space around the dot)
  kDirective,   // `.decl` etc.; text is the word after the dot
  kNumber,      // decimal, 0x hex or 0b binary integer
  kFloat,       // 1.5, 1e3, 2.5e-3
  kString,      // "..." (text unescaped)
  kPunct,       // ( ) , . : ; ! @ { } :- <: = != < <= > >= + - * / % ^ |
  kEnd,
  kError,         // text is the message
  kPreprocessor,  // a line starting with '#' (C preprocessor); text is the rest of the line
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

class TokenCursor {
 public:
  explicit TokenCursor(std::string_view text) : tokens_(Tokenize(text)) {}
  // Over tokens already made (they must end with one kEnd token).
  explicit TokenCursor(std::vector<Token> tokens) : tokens_(std::move(tokens)) {}

  // The token `ahead` positions after the current one (the kEnd token past
  // the end).
  const Token& Peek(size_t ahead = 0) const {
    return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)];
  }
  bool AtEnd() const { return Peek().kind == TokenKind::kEnd; }
  // Returns the current token and moves past it (never past kEnd).
  const Token& Take() {
    const Token& t = tokens_[pos_];
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  bool IsPunct(std::string_view p, size_t ahead = 0) const {
    const Token& t = Peek(ahead);
    return t.kind == TokenKind::kPunct && t.text == p;
  }
  bool IsIdent(std::string_view word, size_t ahead = 0) const {
    const Token& t = Peek(ahead);
    return t.kind == TokenKind::kIdentifier && t.text == word;
  }

  // Absolute positions, for backtracking and look-ahead scans.
  size_t position() const { return pos_; }
  void Seek(size_t position) { pos_ = std::min(position, tokens_.size() - 1); }
  size_t token_count() const { return tokens_.size(); }
  const Token& TokenAt(size_t i) const { return tokens_[std::min(i, tokens_.size() - 1)]; }

 private:
  std::vector<Token> tokens_;  // ends with kEnd
  size_t pos_ = 0;
};

}  // namespace semloc::rules

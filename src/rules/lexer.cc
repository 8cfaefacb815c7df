#include "rules/lexer.h"

#include <cctype>

namespace semloc::rules {
namespace {

bool IsIdentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsIdentChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '?';
}
bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  std::vector<Token> Run() {
    std::vector<Token> out;
    while (true) {
      SkipSpaceAndComments(out);
      if (pos_ >= text_.size()) break;
      size_t start = pos_;
      out.push_back(line_start_ && Peek() == '#' ? PreprocessorLine() : Next());
      out.back().offset = start;
      out.back().end = pos_;
      line_start_ = false;
    }
    out.push_back(Make(TokenKind::kEnd, "", line_, column_));
    out.back().offset = out.back().end = text_.size();
    return out;
  }

 private:
  char Peek(size_t ahead = 0) const {
    return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
  }
  void Advance() {
    if (pos_ >= text_.size()) return;
    if (text_[pos_] == '\n') {
      ++line_;
      column_ = 1;
      line_start_ = true;
    } else {
      ++column_;
    }
    ++pos_;
  }
  static Token Make(TokenKind kind, std::string text, int line, int column) {
    return Token{kind, std::move(text), line, column};
  }

  void SkipSpaceAndComments(std::vector<Token>& out) {
    while (pos_ < text_.size()) {
      char c = Peek();
      if (std::isspace(static_cast<unsigned char>(c))) {
        Advance();
      } else if (c == '/' && Peek(1) == '/') {
        while (pos_ < text_.size() && Peek() != '\n') Advance();
      } else if (c == '/' && Peek(1) == '*') {
        int line = line_, column = column_;
        Advance();
        Advance();
        while (pos_ < text_.size() && !(Peek() == '*' && Peek(1) == '/')) Advance();
        if (pos_ >= text_.size()) {
          out.push_back(Make(TokenKind::kError, "unterminated comment '/*'", line, column));
          out.back().offset = out.back().end = pos_;
          return;
        }
        Advance();
        Advance();
      } else {
        return;
      }
    }
  }

  // '#' to the end of the line, a backslash-newline joining the next one.
  Token PreprocessorLine() {
    int line = line_, column = column_;
    Advance();  // '#'
    std::string text;
    while (pos_ < text_.size() && Peek() != '\n') {
      if (Peek() == '\\' && (Peek(1) == '\n' || (Peek(1) == '\r' && Peek(2) == '\n'))) {
        while (Peek() != '\n') Advance();
        Advance();
        text += ' ';
        continue;
      }
      // Comments end the line (//) or stand for a space (/* */, which may
      // run over lines), as in the C preprocessor; strings are kept whole.
      if (Peek() == '/' && Peek(1) == '/') {
        while (pos_ < text_.size() && Peek() != '\n') Advance();
        break;
      }
      if (Peek() == '/' && Peek(1) == '*') {
        Advance();
        Advance();
        while (pos_ < text_.size() && !(Peek() == '*' && Peek(1) == '/')) Advance();
        Advance();
        Advance();
        text += ' ';
        continue;
      }
      if (Peek() == '"') {
        text += Peek();
        Advance();
        while (pos_ < text_.size() && Peek() != '"' && Peek() != '\n') {
          if (Peek() == '\\' && Peek(1) == '"') {
            text += Peek();
            Advance();
          }
          text += Peek();
          Advance();
        }
        if (Peek() != '"') continue;
      }
      text += Peek();
      Advance();
    }
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    return Make(TokenKind::kPreprocessor, std::move(text), line, column);
  }

  Token Next() {
    int line = line_, column = column_;
    char c = Peek();
    if (c == '.' && IsIdentStart(Peek(1))) {
      Advance();
      std::string word;
      while (IsIdentChar(Peek())) {
        word += Peek();
        Advance();
      }
      return Make(TokenKind::kDirective, word, line, column);
    }
    if (IsIdentStart(c)) {
      std::string word;
      while (true) {
        while (IsIdentChar(Peek())) {
          word += Peek();
          Advance();
        }
        // A qualified name (Soufflé): `a.b` with no space around the dot
        // names relation b of component instance a.
        if (Peek() != '.' || !IsIdentStart(Peek(1))) break;
        word += '.';
        Advance();
      }
      return Make(TokenKind::kIdentifier, word, line, column);
    }
    if (IsDigit(c)) return Number(line, column);
    if (c == '"') return String(line, column);
    static constexpr std::string_view kTwo[] = {":-", "<:", "!=", "<=", ">="};
    for (std::string_view two : kTwo) {
      if (c == two[0] && Peek(1) == two[1]) {
        Advance();
        Advance();
        return Make(TokenKind::kPunct, std::string(two), line, column);
      }
    }
    // [ ] $: not in the language, lexed so that the parser names records and ADTs.
    static constexpr std::string_view kOne = "(),.:;!@{}=<>+-*/%^|[]$";
    if (kOne.find(c) != std::string_view::npos) {
      Advance();
      return Make(TokenKind::kPunct, std::string(1, c), line, column);
    }
    std::string shown =
        std::isprint(static_cast<unsigned char>(c)) ? std::string(1, c) : "\\x" + Hex(c);
    Advance();  // skip it, so that lexing resynchronises on the next character
    return Make(TokenKind::kError, "unexpected character '" + shown + "'", line, column);
  }

  static std::string Hex(char c) {
    static constexpr char kDigits[] = "0123456789abcdef";
    auto u = static_cast<unsigned char>(c);
    return {kDigits[u >> 4], kDigits[u & 15]};
  }

  Token Number(int line, int column) {
    std::string text;
    if (Peek() == '0' && (Peek(1) == 'x' || Peek(1) == 'X' || Peek(1) == 'b' || Peek(1) == 'B')) {
      text += Peek();
      Advance();
      text += Peek();
      Advance();
      while (std::isxdigit(static_cast<unsigned char>(Peek()))) {
        text += Peek();
        Advance();
      }
      return Make(TokenKind::kNumber, text, line, column);
    }
    bool is_float = false;
    while (IsDigit(Peek())) {
      text += Peek();
      Advance();
    }
    if (Peek() == '.' && IsDigit(Peek(1))) {
      is_float = true;
      text += '.';
      Advance();
      while (IsDigit(Peek())) {
        text += Peek();
        Advance();
      }
    }
    if ((Peek() == 'e' || Peek() == 'E') &&
        (IsDigit(Peek(1)) || ((Peek(1) == '-' || Peek(1) == '+') && IsDigit(Peek(2))))) {
      is_float = true;
      text += Peek();
      Advance();
      if (Peek() == '-' || Peek() == '+') {
        text += Peek();
        Advance();
      }
      while (IsDigit(Peek())) {
        text += Peek();
        Advance();
      }
    }
    return Make(is_float ? TokenKind::kFloat : TokenKind::kNumber, text, line, column);
  }

  Token String(int line, int column) {
    Advance();  // opening quote
    std::string value;
    while (pos_ < text_.size() && Peek() != '"') {
      char c = Peek();
      if (c == '\n') break;
      if (c == '\\') {
        char e = Peek(1);
        switch (e) {
          case '"':
            value += '"';
            break;
          case '\\':
            value += '\\';
            break;
          case 'n':
            value += '\n';
            break;
          case 't':
            value += '\t';
            break;
          case 'r':
            value += '\r';
            break;
          case '\'':
            value += '\'';
            break;
          default: {
            Token bad = Make(TokenKind::kError,
                             std::string("unknown escape '\\") + e + "' in string", line_, column_);
            while (pos_ < text_.size() && Peek() != '"' && Peek() != '\n') Advance();
            if (Peek() == '"') Advance();
            return bad;
          }
        }
        Advance();
        Advance();
        continue;
      }
      value += c;
      Advance();
    }
    if (Peek() != '"') return Make(TokenKind::kError, "unterminated string", line, column);
    Advance();
    return Make(TokenKind::kString, value, line, column);
  }

  std::string_view text_;
  bool line_start_ = true;  // nothing but blanks since the last newline
  size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

}  // namespace

std::vector<Token> Tokenize(std::string_view text) { return Lexer(text).Run(); }

}  // namespace semloc::rules

#include "rules/preprocessor.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <string>
#include <string_view>

namespace semloc::rules {
namespace {

// Tokens macros may expand to in one program: past it a chain such as
// #define A B B / #define B C C ... would grow exponentially.
constexpr size_t kMaxExpandedTokens = 1'000'000;
// Macros inside macros, at most (Emit recurses once per level).
constexpr size_t kMaxExpansionDepth = 256;
// Bytes of a directive's word an error message quotes, at most.
constexpr size_t kMaxQuoted = 60;

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool IsNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class Preprocessor {
 public:
  std::vector<Token> Run(std::vector<Token> tokens) {
    for (Token& t : tokens) {
      if (t.kind == TokenKind::kEnd) {
        if (!conditions_.empty()) {
          Error(conditions_.back().opened, "#" + conditions_.back().word + " is not closed",
                "end it with #endif");
        }
        out_.push_back(std::move(t));
        break;
      }
      if (t.kind == TokenKind::kPreprocessor) {
        Directive(t);
      } else if (Active()) {
        std::vector<std::string> expanding;
        Emit(t, expanding);
      }
    }
    return std::move(out_);
  }

 private:
  struct Condition {
    Token opened;
    std::string word;
    bool enclosing_active = true;
    bool taking = true;
    bool in_else = false;
  };

  bool Active() const {
    return conditions_.empty() ||
           (conditions_.back().enclosing_active && conditions_.back().taking);
  }

  void Error(const Token& at, const std::string& message, const std::string& help) {
    Token e = at;
    e.kind = TokenKind::kError;
    e.text = message + (help.empty() ? "" : "\nhelp: " + help);
    out_.push_back(std::move(e));
  }

  void Directive(const Token& t) {
    std::string_view line = Trim(t.text);
    // `# 12 "file"` (a line marker) or a lone '#': nothing to do.
    if (line.empty() || std::isdigit(static_cast<unsigned char>(line.front()))) return;
    const std::string word(Name(line));
    const std::string_view rest = Trim(line.substr(word.size()));
    // Conditionals are read also where tokens are dropped (their nesting).
    if (word == "ifdef" || word == "ifndef" || word == "if") {
      Condition c{t, word, Active()};
      if (word == "if") {
        if (rest != "0" && rest != "1") {
          if (c.enclosing_active)
            Error(t, "#if with an expression is not supported", "use #ifdef NAME or #ifndef NAME");
          c.taking = false;
        } else {
          c.taking = rest == "1";
        }
      } else {
        c.taking = macros_.count(std::string(Name(rest))) == (word == "ifdef" ? 1u : 0u);
      }
      conditions_.push_back(std::move(c));
      return;
    }
    if (word == "else" || word == "endif" || word == "elif") {
      if (conditions_.empty()) {
        Error(t, "#" + word + " without #if", "remove it, or open the block with #ifdef NAME");
        return;
      }
      if (word == "elif") {
        if (conditions_.back().enclosing_active)
          Error(t, "#elif is not supported", "nest #ifdef NAME ... #else ... #endif");
        conditions_.back().taking = false;
      } else if (word == "else") {
        Condition& c = conditions_.back();
        if (c.in_else) Error(t, "a second #else in one #if", "close the block with #endif");
        c.in_else = true;
        c.taking = !c.taking;
      } else {
        conditions_.pop_back();
      }
      return;
    }
    if (!Active()) return;
    if (word.empty()) {
      Error(t, "unexpected character '#'", "preprocessor lines are #include, #define, #ifdef ...");
      return;
    }
    if (word == "include") {
      std::string_view path = rest;
      if (path.size() >= 2 && ((path.front() == '"' && path.back() == '"') ||
                               (path.front() == '<' && path.back() == '>'))) {
        Token directive = t, file = t;
        directive.kind = TokenKind::kDirective;
        directive.text = "include";
        file.kind = TokenKind::kString;
        file.text = std::string(path.substr(1, path.size() - 2));
        out_.push_back(std::move(directive));
        out_.push_back(std::move(file));
      } else {
        Error(t, "#include needs a file name in quotes", "write #include \"file.dl\"");
      }
      return;
    }
    if (word == "define") {
      const std::string name(Name(rest));
      if (name.empty()) {
        Error(t, "#define needs a macro name", "write #define NAME value");
        return;
      }
      std::string_view body = rest.substr(name.size());
      if (!body.empty() && body.front() == '(') {
        Error(t, "function-like macros (#define " + name + "(...)) are not supported",
              "define a relation or a .functor instead");
        return;
      }
      std::vector<Token> tokens = Tokenize(Trim(body));
      tokens.pop_back();  // kEnd
      macros_[name] = std::move(tokens);
      return;
    }
    if (word == "undef") {
      macros_.erase(std::string(Name(rest)));
      return;
    }
    if (word == "pragma") return;
    const std::string quoted = word.size() > kMaxQuoted ? word.substr(0, kMaxQuoted) + "..." : word;
    Error(t, "preprocessor directive '#" + quoted + "' is not supported",
          "the supported ones are #include, #define, #undef, #ifdef, #ifndef, #if 0/1, #else, "
          "#endif");
  }

  static std::string_view Name(std::string_view text) {
    size_t n = 0;
    while (n < text.size() && IsNameChar(text[n])) ++n;
    return text.substr(0, n);
  }

  // `t`, or, for a macro's name, its tokens (expanded again), each located
  // where the name stood; a macro is not expanded inside itself.
  void Emit(const Token& t, std::vector<std::string>& expanding) {
    if (t.kind == TokenKind::kIdentifier && t.text.find('.') != std::string::npos) {
      out_.push_back(t);
      out_.back().text = ExpandQualified(t.text);
      return;
    }
    if (t.kind == TokenKind::kIdentifier) {
      auto it = macros_.find(t.text);
      if (it != macros_.end() &&
          std::find(expanding.begin(), expanding.end(), t.text) == expanding.end()) {
        if (expanding.size() >= kMaxExpansionDepth) {
          if (!overflowed_)
            Error(t, "macro expansion nested deeper than 256 macros",
                  "define the value directly instead of through a chain of macros");
          overflowed_ = true;
          return;
        }
        expanded_ += it->second.size();
        if (expanded_ > kMaxExpandedTokens) {
          if (!overflowed_)
            Error(t, "macro expansion makes more than 1000000 tokens",
                  "a macro that uses another twice doubles at each level");
          overflowed_ = true;
          return;
        }
        expanding.push_back(t.text);
        for (Token m : it->second) {
          m.line = t.line;
          m.column = t.column;
          m.offset = t.offset;
          m.end = t.end;
          Emit(m, expanding);
        }
        expanding.pop_back();
        return;
      }
    }
    out_.push_back(t);
  }

  // A qualified name `a.b` is one token to the lexer but names to cpp: each
  // part that is a macro standing for one name is replaced (followed to at
  // most kMaxExpansionDepth macros).
  std::string ExpandQualified(const std::string& name) const {
    std::string out;
    size_t start = 0;
    while (start <= name.size()) {
      size_t dot = name.find('.', start);
      if (dot == std::string::npos) dot = name.size();
      std::string part = name.substr(start, dot - start);
      for (size_t depth = 0; depth < kMaxExpansionDepth; ++depth) {
        auto it = macros_.find(part);
        if (it == macros_.end() || it->second.size() != 1 ||
            it->second[0].kind != TokenKind::kIdentifier || it->second[0].text == part)
          break;
        part = it->second[0].text;
      }
      out += (out.empty() && start == 0 ? "" : ".") + part;
      start = dot + 1;
    }
    return out;
  }

  std::map<std::string, std::vector<Token>, std::less<>> macros_;
  std::vector<Condition> conditions_;
  std::vector<Token> out_;
  size_t expanded_ = 0;
  bool overflowed_ = false;
};

}  // namespace

std::vector<Token> Preprocess(std::vector<Token> tokens) {
  return Preprocessor().Run(std::move(tokens));
}

}  // namespace semloc::rules

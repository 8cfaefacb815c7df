#include "rules/authoring/formatter.h"

#include <algorithm>
#include <optional>

#include "common/error.h"
#include "rules/diagnostics.h"
#include "rules/lexer.h"
#include "rules/parser.h"

namespace semloc::rules::authoring {
namespace {

constexpr int kWidth = 100;
constexpr int kBodyIndent = 2;
constexpr int kContinuationIndent = 4;

struct Comment {
  std::string text;       // verbatim, trailing white space removed
  bool trailing = false;  // on the line of the token before it
  int newlines_before = 0;
};

// One element of the token stream: a token, or a comment found between two
// tokens (the lexer skips comments; they are recovered from the gaps).
struct Element {
  const Token* token = nullptr;
  std::optional<Comment> comment;
  std::string text;  // the token as spelled in the source
};

struct Statement {
  std::vector<Element> elements;    // tokens and the comments between them
  std::vector<Comment> before;      // own-line comments before the statement
  int newlines_before_token = 0;    // between the last of them (or the code before) and it
  std::optional<Comment> trailing;  // a comment after its last token, same line
  bool directive = false;
  int level = 0;           // component bodies it is inside (each indents by 2)
  bool ends_body = false;  // the '}' of a component body: its comments are the body's
};

int CountNewlines(std::string_view s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

std::string RightTrim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.pop_back();
  return s;
}

// The comments in `gap` (white space and comments only), in order;
// `newlines_after` gets the number of newlines after the last one (or in the
// whole gap when it holds none).
std::vector<Comment> CommentsIn(std::string_view gap, bool after_token,
                                int* newlines_after = nullptr) {
  std::vector<Comment> out;
  size_t i = 0;
  int newlines = 0;
  while (i < gap.size()) {
    if (gap[i] == '\n') {
      ++newlines;
      ++i;
    } else if (gap.compare(i, 2, "//") == 0 || gap.compare(i, 2, "/*") == 0) {
      size_t end;
      if (gap[i + 1] == '/') {
        end = gap.find('\n', i);
        if (end == std::string_view::npos) end = gap.size();
      } else {
        end = gap.find("*/", i + 2);
        end = end == std::string_view::npos ? gap.size() : end + 2;
      }
      out.push_back({RightTrim(std::string(gap.substr(i, end - i))),
                     after_token && newlines == 0 && out.empty(), newlines});
      newlines = 0;
      i = end;
    } else {
      ++i;
    }
  }
  if (newlines_after != nullptr) *newlines_after = newlines;
  return out;
}

bool IsPunct(const Element* e, std::string_view p) {
  return e != nullptr && e->token != nullptr && e->token->kind == TokenKind::kPunct &&
         e->token->text == p;
}

class StatementPrinter {
 public:
  explicit StatementPrinter(const Statement& s) : s_(s), width_(kWidth - kBodyIndent * s.level) {
    // .comp / .init: type lists print as Graph<T>, a base list as ` : `.
    type_list_ = s.directive && !s.elements.empty() && s.elements[0].token != nullptr &&
                 (s.elements[0].token->text == "comp" || s.elements[0].token->text == "init");
    // Token indices, the bracket depth before each, and whether a '-' is unary.
    int depth = 0;
    const Element* prev = nullptr;
    for (size_t i = 0; i < s.elements.size(); ++i) {
      const Element& e = s.elements[i];
      depth_.push_back(depth);
      unary_.push_back(false);
      word_operator_.push_back(false);
      if (e.token == nullptr) continue;
      const Token& t = *e.token;
      word_operator_[i] = IsWordOperatorToken(t, prev ? prev->token : nullptr);
      if (t.kind == TokenKind::kPunct) {
        if (t.text == "-") {
          unary_[i] = prev == nullptr || word_operator_[prev - s.elements.data()] ||
                      (prev->token->kind == TokenKind::kPunct &&
                       (prev->token->text != ")" && prev->token->text != "}"));
        }
        if (t.text == "(" || t.text == "{") ++depth;
        if ((t.text == ")" || t.text == "}") && depth > 0) --depth;
      }
      prev = &e;
    }
  }

  // band, lor, bnot, ... used as an operator (`X band -1`, `lnot (X)`), not
  // as a name (`.decl land(...)`, `land(1).`): bnot and lnot are always
  // operators (they cannot name a relation), the binary ones only after an
  // operand.
  static bool IsWordOperatorToken(const Token& t, const Token* before) {
    if (t.kind != TokenKind::kIdentifier || !IsWordOperator(t.text)) return false;
    if (t.text == "bnot" || t.text == "lnot") return true;
    if (before == nullptr) return false;
    const Token& b = *before;
    return b.kind == TokenKind::kNumber || b.kind == TokenKind::kFloat ||
           b.kind == TokenKind::kString ||
           (b.kind == TokenKind::kIdentifier && !IsWordOperator(b.text)) ||
           (b.kind == TokenKind::kPunct && (b.text == ")" || b.text == "}"));
  }

  std::string Print() {
    // One line when it fits and holds no comment.
    std::string flat = Flat(0, s_.elements.size());
    bool has_comment = std::any_of(s_.elements.begin(), s_.elements.end(),
                                   [](const Element& e) { return e.comment.has_value(); });
    if (!has_comment && static_cast<int>(flat.size()) <= width_) return flat;
    return Broken();
  }

 private:
  const Element* PrevToken(size_t i) const {
    for (size_t j = i; j-- > 0;) {
      if (s_.elements[j].token != nullptr) return &s_.elements[j];
    }
    return nullptr;
  }

  // Whether a space separates token i from the token before it.
  bool SpaceBefore(size_t i) const {
    const Element* prev = PrevToken(i);
    if (prev == nullptr) return false;
    const Token& t = *s_.elements[i].token;
    const Token& p = *prev->token;
    size_t prev_index = static_cast<size_t>(prev - s_.elements.data());
    auto punct = [](const Token& x, std::string_view v) {
      return x.kind == TokenKind::kPunct && x.text == v;
    };
    if (punct(t, ",") || punct(t, ")")) return false;
    if (punct(t, ".") && i + 1 == s_.elements.size()) return false;
    if (punct(p, "(") || punct(p, "!") || punct(p, "@")) return false;
    if (punct(p, "-") && unary_[prev_index]) return false;
    if (punct(t, "(") && p.kind == TokenKind::kIdentifier && !word_operator_[prev_index])
      return false;
    if (s_.directive && depth_[i] > 0 && (punct(t, "=") || punct(p, "="))) return false;
    if (type_list_ && (punct(t, "<") || punct(p, "<") || punct(t, ">"))) return false;
    if (s_.directive && punct(t, ":") && !type_list_) return false;
    return true;
  }

  std::string Flat(size_t begin, size_t end) const {
    std::string out;
    for (size_t i = begin; i < end; ++i) {
      const Element& e = s_.elements[i];
      if (e.token == nullptr) continue;
      if (i > begin && SpaceBefore(i)) out += ' ';
      out += e.text;
    }
    return out;
  }

  bool IsBreakToken(size_t i) const {
    const Element& e = s_.elements[i];
    return IsPunct(&e, ",") || IsPunct(&e, ";") || IsPunct(&e, ":-");
  }

  // Width of the text from token i up to and including the next break token
  // at depth <= depth(i), or up to a comment or the statement's end; with
  // `to_bracket`, only up to the first opening bracket (a functor's or an
  // atom's name and the bracket) when the segment has one.
  int SegmentWidth(size_t i, bool to_bracket = false) const {
    int width = 0;
    for (size_t j = i; j < s_.elements.size(); ++j) {
      const Element& e = s_.elements[j];
      if (e.comment) break;
      if (j > i && SpaceBefore(j)) ++width;
      width += static_cast<int>(e.text.size());
      if (to_bracket && (IsPunct(&e, "(") || IsPunct(&e, "{"))) break;
      if (j > i && IsBreakToken(j) && depth_[j] <= depth_[i]) break;
    }
    return width;
  }

  // At a break opportunity before token i: break when the segment does not
  // fit on this line but would on a fresh one, or when not even its head
  // (up to its bracket) fits here. A segment too long for any line stays
  // where it is and breaks inside its brackets.
  bool ShouldBreak(size_t i) const {
    int indent = ContextIndent();
    if (column_ <= indent) return false;
    int segment = SegmentWidth(i);
    if (column_ + 1 + segment <= width_) return false;
    if (indent + segment <= width_) return true;
    return column_ + 1 + SegmentWidth(i, true) > width_;
  }

  int ContextIndent() const {
    if (!open_columns_.empty()) return open_columns_.back();
    return after_neck_ ? kBodyIndent : kContinuationIndent;
  }

  void NewLine(int indent) {
    out_ = RightTrim(std::move(out_));
    out_ += '\n';
    out_.append(static_cast<size_t>(indent), ' ');
    column_ = indent;
    at_line_start_ = true;
  }

  void Emit(const std::string& text) {
    out_ += text;
    column_ += static_cast<int>(text.size());
    at_line_start_ = false;
  }

  std::string Broken() {
    bool pending_break = false;  // the previous token was a break opportunity
    bool forced = false;         // a comment ended the line
    for (size_t i = 0; i < s_.elements.size(); ++i) {
      const Element& e = s_.elements[i];
      if (e.comment) {
        if (!e.comment->trailing && !at_line_start_) NewLine(ContextIndent());
        if (e.comment->trailing && !at_line_start_) Emit("  ");
        Emit(e.comment->text);
        NewLine(ContextIndent());
        forced = true;
        pending_break = false;
        continue;
      }
      const Token& t = *e.token;
      if (forced) {
        forced = false;
      } else if (pending_break) {
        const Element* prev = PrevToken(i);
        if (IsPunct(prev, ":-")) {
          after_neck_ = true;
          NewLine(kBodyIndent);
        } else if (ShouldBreak(i)) {
          NewLine(ContextIndent());
        } else {
          Emit(" ");
        }
      } else if (!at_line_start_ && SpaceBefore(i)) {
        Emit(" ");
      }
      Emit(e.text);
      if (t.kind == TokenKind::kPunct) {
        if (t.text == "(") open_columns_.push_back(column_);
        if (t.text == "{") open_columns_.push_back(column_ + 1);
        if ((t.text == ")" || t.text == "}") && !open_columns_.empty()) open_columns_.pop_back();
      }
      pending_break = IsBreakToken(i);
      if (t.kind == TokenKind::kPunct && t.text == ":-") after_neck_ = true;
    }
    return RightTrim(std::move(out_));
  }

  const Statement& s_;
  int width_;
  bool type_list_ = false;
  std::vector<int> depth_;
  std::vector<bool> unary_;
  std::vector<bool> word_operator_;  // IsWordOperatorToken, by element
  std::vector<int> open_columns_;
  std::string out_;
  int column_ = 0;
  bool at_line_start_ = true;
  bool after_neck_ = false;
};

// Splits the token stream into statements. A clause ends at '.' at depth 0;
// a directive ends before a token that starts a new line at depth 0 unless
// the line break sits next to a token that continues it (: <: = , |), and
// before a clause that follows it on its line (`.decl a(x: number) a(1).`):
// at depth 0, a name followed by '(' or ':-' that neither the directive's
// keyword nor a continuing token leads to can only be a clause's head.
std::vector<Statement> SplitStatements(const std::string& text, const std::vector<Token>& tokens,
                                       std::vector<Comment>& final_comments) {
  std::vector<Statement> statements;
  Statement current;
  bool open = false;
  int depth = 0;
  int level = 0;  // component bodies open
  size_t previous_end = 0;
  const Token* previous = nullptr;
  // A line break after one of these, or before one of these or a ')', does
  // not end a directive.
  auto continues = [](const Token& t) {
    return t.kind == TokenKind::kPunct &&
           (t.text == ":" || t.text == "<:" || t.text == "=" || t.text == "," || t.text == "|");
  };
  auto closes = [](const Token& t) { return t.kind == TokenKind::kPunct && t.text == ")"; };
  auto close = [&]() {
    statements.push_back(std::move(current));
    current = Statement();
    open = false;
    depth = 0;
  };
  auto punct = [](const Token& t, std::string_view p) {
    return t.kind == TokenKind::kPunct && t.text == p;
  };
  // The '}' that ends a component body (not one of an aggregate).
  auto ends_body = [&](const Token& t) {
    return level > 0 && punct(t, "}") && (!open || (current.directive && depth == 0));
  };
  auto starts_clause = [&](size_t i) {
    const Token& t = tokens[i];
    if (t.kind != TokenKind::kIdentifier || previous == nullptr || i + 1 >= tokens.size()) {
      return false;
    }
    const Token& next = tokens[i + 1];
    return previous->kind != TokenKind::kDirective && !continues(*previous) &&
           next.kind == TokenKind::kPunct && (next.text == "(" || next.text == ":-");
  };
  for (size_t i = 0; i < tokens.size(); ++i) {
    const Token& t = tokens[i];
    std::string_view gap(text.data() + previous_end, t.offset - previous_end);
    bool new_line = previous != nullptr && CountNewlines(gap) > 0;
    if (open && current.directive && depth == 0 && t.kind != TokenKind::kEnd &&
        (t.kind == TokenKind::kDirective || starts_clause(i) || ends_body(t) ||
         (new_line && !continues(t) && !closes(t) && !continues(*previous) &&
          !(punct(t, "{") && current.elements[0].token->text == "comp")))) {
      close();
    }
    const bool body_end = ends_body(t);
    if (body_end) --level;
    int newlines_after = 0;
    std::vector<Comment> comments = CommentsIn(gap, previous != nullptr, &newlines_after);
    if (t.kind == TokenKind::kEnd) {
      // Comments after the last statement: a trailing one stays on its line
      // (after a directive, which only the end closes, too).
      if (open) close();
      if (!statements.empty() && !comments.empty() && comments[0].trailing) {
        statements.back().trailing = comments[0];
        comments.erase(comments.begin());
      }
      final_comments = comments;
      break;
    }
    if (!open) {
      if (!comments.empty() && comments[0].trailing && !statements.empty()) {
        statements.back().trailing = comments[0];
        comments.erase(comments.begin());
      }
      current.before = comments;
      current.newlines_before_token = newlines_after;
      current.directive = t.kind == TokenKind::kDirective;
      current.level = level;
      open = true;
    } else {
      for (Comment& c : comments) current.elements.push_back({nullptr, c, ""});
    }
    current.elements.push_back({&t, std::nullopt, text.substr(t.offset, t.end - t.offset)});
    const bool header = current.directive && depth == 0 && punct(t, "{") &&
                        current.elements[0].token->text == "comp";
    if (body_end || header) {
      // `.comp C {` and `}` are statements of their own; the body's indent.
      if (header) ++level;
      current.ends_body = body_end;
      previous_end = t.end;
      previous = &t;
      close();
      continue;
    }
    if (t.kind == TokenKind::kPunct) {
      if (t.text == "(" || t.text == "{") ++depth;
      if ((t.text == ")" || t.text == "}") && depth > 0) --depth;
      if (!current.directive && depth == 0 && t.text == ".") close();
    }
    previous_end = t.end;
    previous = &t;
  }
  return statements;
}

// A rendering of everything the parser keeps, for the round-trip check.
std::string Canonical(const Program& p) {
  std::string out;
  for (const TypeDeclaration& t : p.types) {
    out += ".type " + t.name + (t.alias || !t.union_members.empty() ? " = " : " <: ") + t.base;
    for (size_t i = 1; i < t.union_members.size(); ++i) out += " | " + t.union_members[i];
    out += "\n";
  }
  for (const Declaration& d : p.declarations) {
    out += ".decl " + d.name + "(";
    for (const Attribute& a : d.attributes) out += a.name + ":" + a.type_name + ",";
    out += ")\n";
  }
  for (const FunctorDeclaration& f : p.functors) {
    out += ".functor " + f.name + "(";
    for (const std::string& t : f.parameter_types) out += t + ",";
    out += "):" + f.result_type + "\n";
  }
  for (const IoDirective& d : p.directives) {
    out += "." + std::to_string(static_cast<int>(d.kind)) + " " + d.relation;
    for (const auto& [k, v] : d.parameters) out += " " + k + "=" + v;
    out += "\n";
  }
  for (const Clause& c : p.clauses) {
    out += ToString(c.head) + " :-";
    for (const Literal& l : c.body) out += " " + ToString(l);
    out += "\n";
  }
  return out;
}

std::vector<std::string> AllComments(const std::string& text) {
  std::vector<std::string> out;
  std::vector<Token> tokens = Tokenize(text);
  size_t previous_end = 0;
  for (const Token& t : tokens) {
    for (Comment& c :
         CommentsIn(std::string_view(text).substr(previous_end, t.offset - previous_end), false)) {
      out.push_back(RightTrim(c.text));
    }
    previous_end = t.end;
  }
  return out;
}

Program ParseOrThrow(const std::string& text, const std::string& file_name) {
  DiagnosticList diagnostics;
  Program program = ParseProgramText(text, file_name, diagnostics);
  std::map<std::string, std::string> sources = program.sources;
  sources[file_name] = text;
  diagnostics.ThrowIfErrors(sources);
  return program;
}

}  // namespace

std::optional<std::pair<int, int>> FirstPreprocessorLine(const std::string& text) {
  for (const Token& t : Tokenize(text))
    if (t.kind == TokenKind::kPreprocessor) return std::pair{t.line, t.column};
  return std::nullopt;
}

std::string FormatProgram(const std::string& text, const std::string& file_name) {
  if (std::optional<std::pair<int, int>> at = FirstPreprocessorLine(text)) {
    ThrowInput(file_name + ":" + std::to_string(at->first) + ":" + std::to_string(at->second) +
               ": rules fmt does not format programs with preprocessor lines ('#...'); the file "
               "was left as it is\nhelp: use .include instead of #include to have it formatted");
  }
  Program before = ParseOrThrow(text, file_name);
  std::vector<Token> tokens = Tokenize(text);
  std::vector<Comment> final_comments;
  std::vector<Statement> statements = SplitStatements(text, tokens, final_comments);

  // At most one blank line wherever the source has one or more.
  std::string out;
  auto comment_block = [&out](const std::vector<Comment>& comments) {
    for (const Comment& c : comments) {
      if (!out.empty() && c.newlines_before > 1) out += "\n";
      out += c.text + "\n";
    }
  };
  for (const Statement& st : statements) {
    const std::string indent(static_cast<size_t>(kBodyIndent * st.level), ' ');
    const std::string comment_indent =
        st.ends_body ? indent + std::string(kBodyIndent, ' ') : indent;
    for (const Comment& c : st.before) {
      if (!out.empty() && c.newlines_before > 1) out += "\n";
      out += comment_indent + c.text + "\n";
    }
    if (!out.empty() && st.newlines_before_token > 1) out += "\n";
    // Every line of the statement indented by its component level.
    const std::string printed = StatementPrinter(st).Print();
    out += indent;
    for (char c : printed) {
      out += c;
      if (c == '\n' && !indent.empty()) out += indent;
    }
    if (st.trailing) out += "  " + st.trailing->text;
    out += "\n";
  }
  comment_block(final_comments);

  // The round trip: the same program, the same comments.
  Program after = ParseOrThrow(out, file_name);
  if (Canonical(before) != Canonical(after) || AllComments(text) != AllComments(out)) {
    ThrowRuntime(file_name +
                 ": internal error: the formatted text would change the program or its "
                 "comments; the file was left as it is (please report this)");
  }
  return out;
}

std::string UnifiedDiff(const std::string& before, const std::string& after,
                        const std::string& file_name) {
  if (before == after) return "";
  auto lines = [](const std::string& s) {
    std::vector<std::string> out;
    size_t begin = 0;
    while (begin < s.size()) {
      size_t end = s.find('\n', begin);
      if (end == std::string::npos) end = s.size();
      out.push_back(s.substr(begin, end - begin));
      begin = end + 1;
    }
    return out;
  };
  std::vector<std::string> a = lines(before), b = lines(after);
  // Longest common subsequence table (files are small).
  size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> lcs(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = n; i-- > 0;) {
    for (size_t j = m; j-- > 0;) {
      lcs[i][j] = a[i] == b[j] ? lcs[i + 1][j + 1] + 1 : std::max(lcs[i + 1][j], lcs[i][j + 1]);
    }
  }
  struct Line {
    char op;  // ' ', '-', '+'
    std::string text;
    size_t a_line, b_line;  // 1-based line numbers before the line
  };
  std::vector<Line> script;
  size_t i = 0, j = 0;
  while (i < n || j < m) {
    if (i < n && j < m && a[i] == b[j]) {
      script.push_back({' ', a[i], i, j});
      ++i;
      ++j;
    } else if (i < n && (j == m || lcs[i + 1][j] >= lcs[i][j + 1])) {
      script.push_back({'-', a[i], i, j});
      ++i;
    } else {
      script.push_back({'+', b[j], i, j});
      ++j;
    }
  }
  std::string out = "--- a/" + file_name + "\n+++ b/" + file_name + "\n";
  constexpr size_t kContext = 3;
  size_t k = 0;
  while (k < script.size()) {
    if (script[k].op == ' ') {
      ++k;
      continue;
    }
    size_t start = k >= kContext ? k - kContext : 0;
    size_t end = k;
    // Extend the hunk while changes are within 2 * context of each other.
    while (end < script.size()) {
      if (script[end].op != ' ') {
        ++end;
        continue;
      }
      size_t run = end;
      while (run < script.size() && script[run].op == ' ') ++run;
      if (run == script.size() || run - end > 2 * kContext) break;
      end = run;
    }
    size_t stop = std::min(script.size(), end + kContext);
    size_t a_count = 0, b_count = 0;
    for (size_t x = start; x < stop; ++x) {
      if (script[x].op != '+') ++a_count;
      if (script[x].op != '-') ++b_count;
    }
    out += "@@ -" + std::to_string(script[start].a_line + 1) + "," + std::to_string(a_count) +
           " +" + std::to_string(script[start].b_line + 1) + "," + std::to_string(b_count) +
           " @@\n";
    for (size_t x = start; x < stop; ++x) out += script[x].op + script[x].text + "\n";
    k = stop;
  }
  return out;
}

}  // namespace semloc::rules::authoring

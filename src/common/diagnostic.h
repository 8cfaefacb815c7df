// Diagnostic: a message about a place in a source text, rendered the way
// compilers do:
//
//   rules/plausibility.dl:12:7: error: variable 'H' is not grounded
//      12 | bad(D) :- det(D, _), H > 2.
//         |                      ^
//   help: bind 'H' in a positive body atom, e.g. height(D, H).
//
// Used by every parser and loader that reads a file (rules, queries, maps,
// logs, tests) so that all of semloc's errors look alike.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace semloc {

// A position in a source text; line and column are 1-based, 0 means unknown.
struct SourceLocation {
  std::string file;  // "" for text that did not come from a file (a query)
  int line = 0;
  int column = 0;

  // "file:line:col", "file:line", "file" or "line:col", whichever is known.
  std::string ToString() const;
};

struct Diagnostic {
  enum class Severity { kError, kWarning, kNote };

  Severity severity = Severity::kError;
  SourceLocation location;
  std::string message;  // one sentence of cause
  std::string help;     // one sentence of remedy, may be empty

  // Renders the diagnostic; `source` is the whole text the location points
  // into (may be empty: then no caret line is drawn).
  std::string Render(std::string_view source) const;
};

// Returns line `line` (1-based) of `text` without its newline, or "".
std::string_view LineOf(std::string_view text, int line);

}  // namespace semloc

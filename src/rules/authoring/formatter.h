// Formatter: the one canonical layout of rule programs (`semloc rules fmt`).
//
// Layout: one statement after another, at most one blank line between
// statements (blank lines inside a statement are dropped); canonical spacing
// (`a, b`, `X + 1`, `!r(X)`, `@f(X)`, `x: symbol` in declarations,
// `count : { ... }`); a statement that fits in 100 columns stays on one line;
// a longer rule breaks after `:-` and its body continues indented by 2,
// filled greedily; an argument list that does not fit wraps aligned after
// its opening bracket. Tokens keep their spelling (strings, numbers).
// Comments are kept where they are: own-line comments on their own line
// (indented like the code around them), trailing comments after two spaces.
//
// Contract: FormatProgram() parses the text first; text that does not parse
// is Error(kInput) with every diagnostic rendered (file:line:col, caret).
// The result parses to the same program (same declarations, directives and
// clauses, compared through their source rendering) and holds the same
// comments in the same order; the function checks both and throws
// Error(kRuntime) rather than return text that would change the program.
// Formatting is idempotent: FormatProgram(FormatProgram(t)) == FormatProgram(t).
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace semloc::rules::authoring {

// Where the first preprocessor line ('#define ...', preprocessor.h) of
// `text` starts, if it has one: FormatProgram refuses such programs (a
// macro's use and its value read alike to the round-trip check), and
// `semloc rules fmt` leaves them as they are.
std::optional<std::pair<int, int>> FirstPreprocessorLine(const std::string& text);

// Formats program `text`; `file_name` names it in diagnostics and resolves
// its `.include`s (which are parsed but not formatted).
std::string FormatProgram(const std::string& text, const std::string& file_name);

// A unified diff (`--- a/FILE`, `+++ b/FILE`, @@ hunks, 3 lines of context)
// of two texts; "" when they are equal.
std::string UnifiedDiff(const std::string& before, const std::string& after,
                        const std::string& file_name);

}  // namespace semloc::rules::authoring

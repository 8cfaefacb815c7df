// Soufflé's string constraints, the body literals match(pattern, text) and
// contains(part, text) (negated: !match(...), !contains(...)).
//
// Contract:
//  - match is true when the whole of `text` matches `pattern` (as Soufflé's
//    std::regex_match). Patterns are RE2 syntax, which for the patterns
//    rules are written with (classes, groups, alternation, repetition,
//    anchors) reads as Soufflé's ECMAScript; it lacks backreferences and
//    lookaround. Why RE2: it matches in time linear in the text with
//    bounded memory, so a pattern sent to the service cannot hang it or
//    overflow its stack (libstdc++'s std::regex recurses per character).
//  - A pattern that does not compile matches nothing, as in Soufflé; a
//    pattern written as a constant is checked by the analysis instead
//    (PatternError), so that mistake is a file:line:col error.
//  - Texts and patterns are bytes (Latin-1 to RE2), as Soufflé's std::regex
//    reads them: '.' matches one byte, whether or not the text is UTF-8.
//  - contains is true when `part` occurs in `text` (the empty part always).
//  - TextPatterns caches compiled patterns by a caller's key (the engine
//    uses the pattern's symbol id); it is not thread-safe: one per engine.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace re2 {
class RE2;
}

namespace semloc::rules {

// Memory one compiled pattern may take (RE2's max_mem); a larger pattern
// (e.g. \pL{300}) does not compile. With TextPatterns::kMaxCached this bounds
// the cache at 256 MiB.
inline constexpr int64_t kMaxPatternBytes = 1 << 20;

// RE2's message when `pattern` does not compile, else nullopt.
std::optional<std::string> PatternError(std::string_view pattern);

// contains(part, text).
bool TextContains(std::string_view part, std::string_view text);

class TextPatterns {
 public:
  // Compiled patterns kept at most (a program computing patterns from data
  // would otherwise grow the cache without bound); past it the cache starts over.
  static constexpr size_t kMaxCached = 256;

  TextPatterns();
  ~TextPatterns();
  TextPatterns(const TextPatterns&) = delete;
  TextPatterns& operator=(const TextPatterns&) = delete;

  // match(pattern, text); `key` names the pattern text (equal keys, equal
  // patterns).
  bool Matches(uint64_t key, std::string_view pattern, std::string_view text);

 private:
  std::unordered_map<uint64_t, std::unique_ptr<re2::RE2>> compiled_;
};

}  // namespace semloc::rules

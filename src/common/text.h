// Small text utilities shared by the stages: reading whole files with a clear
// error, and the edit distance behind every "did you mean" suggestion.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace semloc {

// Reads a whole file; throws Error(kInput) naming the path when it cannot.
std::string ReadFile(const std::string& path);

// Creates folder `dir` (and its parents) unless it exists; throws
// Error(kInput) "dir: cannot create the <what>: <reason>" when it cannot, so
// that a command fails before its work, not with an internal error after it.
void CreateFolder(const std::string& dir, const std::string& what);

// The parts separated by `separator` ("a|b|c").
std::string JoinStrings(const std::vector<std::string>& parts, std::string_view separator);

// Edit distance (insertions, deletions, substitutions, adjacent swaps).
size_t EditDistance(std::string_view a, std::string_view b);

// The offset of the first byte of `text` that does not begin a well-formed
// UTF-8 sequence (RFC 3629: no overlong forms, no surrogates, at most
// U+10FFFF), or npos when the whole text is UTF-8.
size_t FirstInvalidUtf8(std::string_view text);

// The candidate closest to `word` when it is close enough to be a plausible
// typo (distance <= max(1, len/3)), else nothing.
std::optional<std::string> ClosestMatch(std::string_view word,
                                        const std::vector<std::string>& candidates);

// " (did you mean 'x'?)" or "" when there is no close candidate.
std::string DidYouMean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace semloc

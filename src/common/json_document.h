// The one JSON builder of semloc. ParseJsonDocument, under every loader
// (maps, beliefs, manifests, camera and model files, JSON Lines logs and
// facts), makes any bad JSON — a syntax error or a number beyond double range
// (1e400), at file:line:col; a key given twice in one object, at its JSON
// path — an input error, never an "internal error" from the JSON library.
// The service's request bodies (service/request.h) go through the same
// ParseJsonValue with stricter rules (depth, integers within int64).
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "common/diagnostic.h"

namespace semloc {

// The 1-based line and column of byte `byte` as nlohmann reports it (the
// 1-based offset of the last character read) in `text`.
SourceLocation LocationOfByte(const std::string& text, const std::string& file, size_t byte);

// What ParseJsonValue refuses beyond JSON's grammar (always: a key given
// twice in one object, which nlohmann would resolve to the last value).
struct JsonRules {
  // The document's own path: "$" gives "$.a.b[0]", "" gives "a.b[0]".
  std::string root_path = "$";
  // Containers nested deeper are refused (0: every container); unset: any
  // depth.
  std::optional<int> max_depth;
  // Integers beyond int64 are refused: an unsigned above INT64_MAX, and an
  // integer lexeme only a double holds (99999999999999999999).
  bool integers_within_int64 = false;
};

// Why a text is not a JSON value that meets the rules.
struct JsonFailure {
  enum class Kind { kSyntax, kDuplicateKey, kTooDeep, kNumberRange };
  Kind kind = Kind::kSyntax;
  // The path of the value (of the key, for kDuplicateKey) being read.
  std::string path;
  size_t byte = 0;  // kSyntax: nlohmann's position (LocationOfByte)
  // kSyntax: nlohmann's what(), "[json.exception...] parse error at ...";
  // else a message without the path ("nested deeper than 32 levels").
  std::string message;
};

// The one SAX builder of the JSON readers: parses `text` into `out`, or
// returns the failure (nlohmann throws nothing).
std::optional<JsonFailure> ParseJsonValue(std::string_view text, const JsonRules& rules,
                                          nlohmann::json& out);

// How deep ParseJsonDocument lets containers nest. No semloc file comes near
// it (a map is 4 levels deep); an unknown field a log carries along may be
// any JSON, but a value nested 100,000 deep overflowed the stack when the
// frame copied it, and its error path took time quadratic in the depth.
inline constexpr int kMaxDocumentDepth = 256;

// Parses `text`, the content of `file`, as one JSON value (containers nested
// at most kMaxDocumentDepth deep). Throws
// Error(kInput): "file:line:col: error: invalid JSON: <cause>" (with the
// line and a caret, and `help` when given), or "file: $.a.b: key given twice
// in one object". For JSON Lines, `line` is the number of the line `text`
// is: the location names it and no excerpt is drawn.
nlohmann::json ParseJsonDocument(const std::string& text, const std::string& file,
                                 const std::string& help = "", int line = 0);

}  // namespace semloc

// ParseJsonDocument: the one JSON parser of every loader (maps, beliefs,
// manifests, camera and model files, JSON Lines logs and facts), so that any
// bad JSON — a syntax error or a number beyond double range (1e400), at
// file:line:col; a key given twice in one object, at its JSON path — is an
// input error, never an "internal error" from the JSON library.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "common/diagnostic.h"

namespace semloc {

// The 1-based line and column of byte `byte` as nlohmann reports it (the
// 1-based offset of the last character read) in `text`.
SourceLocation LocationOfByte(const std::string& text, const std::string& file, size_t byte);

// Parses `text`, the content of `file`, as one JSON value. Throws
// Error(kInput): "file:line:col: error: invalid JSON: <cause>" (with the
// line and a caret, and `help` when given), or "file: $.a.b: key given twice
// in one object". For JSON Lines, `line` is the number of the line `text`
// is: the location names it and no excerpt is drawn.
nlohmann::json ParseJsonDocument(const std::string& text, const std::string& file,
                                 const std::string& help = "", int line = 0);

}  // namespace semloc

// Reading the small JSON files of the vision stage (camera files, training
// sidecars) with errors that point into the file: "file:line:col: ..." for
// syntax errors, "file: unknown field "x" (did you mean "y"?)" for typos.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace semloc::vision {

// Parses `path` as a JSON object; throws Error(kInput) naming the file (and
// the place of a syntax error) otherwise. `what` says what the file is.
nlohmann::json ReadJsonObjectFile(const std::string& path, const std::string& what);

// Throws Error(kInput) on the first key of `j` not in `known`.
void CheckKnownFields(const nlohmann::json& j, const std::vector<std::string>& known,
                      const std::string& path);

}  // namespace semloc::vision

// JSON Lines input (one JSON value per line), shared by the formats that use
// it (detection logs, image lists): blank lines are skipped, a trailing CR is
// dropped, and a line that is not JSON (or gives a key twice) is an
// Error(kInput) from ParseJsonDocument that names the file, the line and the
// byte where parsing stopped ("log.jsonl:3:17: error: invalid JSON: ...").
// What a value must contain is the caller's business.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace semloc {

class JsonLinesReader {
 public:
  // Opens `path`; throws Error(kInput) "<path>: cannot open <document>".
  // `line_noun` names one line in errors' help ("each line must be one frame").
  JsonLinesReader(const std::string& path, const std::string& document, std::string line_noun);

  // Parses the next non-blank line into `value`; false at the end of the
  // file. Throws Error(kRuntime) on a read error.
  bool Next(nlohmann::json& value);

  int line() const { return line_; }  // 1-based line of the last value
  std::string where() const;          // "path:line" of the last value
  const std::string& path() const { return path_; }

 private:
  std::string path_, line_noun_;
  std::ifstream in_;
  int line_ = 0;
};

}  // namespace semloc

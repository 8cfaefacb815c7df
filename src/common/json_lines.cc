#include "common/json_lines.h"

#include "common/error.h"

namespace semloc {

JsonLinesReader::JsonLinesReader(const std::string& path, const std::string& document,
                                 std::string line_noun)
    : path_(path), line_noun_(std::move(line_noun)), in_(path, std::ios::binary) {
  if (!in_) ThrowInput(path + ": cannot open " + document);
}

std::string JsonLinesReader::where() const { return path_ + ":" + std::to_string(line_); }

bool JsonLinesReader::Next(nlohmann::json& value) {
  std::string text;
  while (std::getline(in_, text)) {
    ++line_;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos) continue;  // blank line
    try {
      value = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      // e.byte is the 1-based byte offset in the line where parsing stopped.
      ThrowInput(where() + ":" + std::to_string(e.byte) + ": not valid JSON: " + e.what());
    } catch (const nlohmann::json::exception& e) {
      // nlohmann rejects numbers beyond double range (1e999) this way.
      ThrowInput(where() + ": not a valid " + line_noun_ + ": " + e.what());
    }
    return true;
  }
  if (in_.bad()) ThrowRuntime(path_ + ": read error");
  return false;
}

}  // namespace semloc

#include "common/json_lines.h"

#include "common/error.h"
#include "common/json_document.h"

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
    value =
        ParseJsonDocument(text, path_, "each line must be one " + line_noun_ + " (JSON)", line_);
    return true;
  }
  if (in_.bad()) ThrowRuntime(path_ + ": read error");
  return false;
}

}  // namespace semloc

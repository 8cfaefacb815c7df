#include "vision/json_file.h"

#include <algorithm>

#include "common/diagnostic.h"
#include "common/error.h"
#include "common/text.h"

namespace semloc::vision {

nlohmann::json ReadJsonObjectFile(const std::string& path, const std::string& what) {
  std::string text = ReadFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the 1-based offset of the offending character.
    size_t offset = e.byte > 0 ? std::min<size_t>(e.byte - 1, text.size()) : 0;
    SourceLocation loc{path, 1, 1};
    for (size_t i = 0; i < offset; ++i) {
      if (text[i] == '\n') {
        ++loc.line;
        loc.column = 1;
      } else {
        ++loc.column;
      }
    }
    ThrowInput(loc.ToString() + ": " + what + " is not valid JSON: " + e.what());
  }
  if (!j.is_object()) ThrowInput(path + ": " + what + " must be a JSON object");
  return j;
}

void CheckKnownFields(const nlohmann::json& j, const std::vector<std::string>& known,
                      const std::string& path) {
  for (const auto& [key, value] : j.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      ThrowInput(path + ": unknown field \"" + key + "\"" + DidYouMean(key, known));
    }
  }
}

}  // namespace semloc::vision

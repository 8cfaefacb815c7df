#include "vision/json_file.h"

#include <algorithm>

#include "common/diagnostic.h"
#include "common/error.h"
#include "common/json_document.h"
#include "common/text.h"

namespace semloc::vision {

nlohmann::json ReadJsonObjectFile(const std::string& path, const std::string& what) {
  const nlohmann::json j =
      ParseJsonDocument(ReadFile(path), path, "the " + what + " must be one JSON object");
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

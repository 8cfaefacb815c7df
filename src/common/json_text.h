// Words for JSON values in error messages ("must be a number, not a
// string"), shared by every loader of a JSON format (maps, logs, ...).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace semloc {

// "a number", "a string", "a boolean", "null", "an array" or "an object".
inline std::string JsonTypeName(const nlohmann::json& j) {
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_boolean()) return "a boolean";
  if (j.is_null()) return "null";
  if (j.is_array()) return "an array";
  return "an object";
}

}  // namespace semloc

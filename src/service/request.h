// Request validation for the HTTP service: one strict JSON parser and one
// path-aware field reader shared by every endpoint, so that every bad
// request gets the same kind of answer, a RequestError naming the bad field
// by its path ("facts[2].args[0]: must be a string or a number, got null").
//
// ParseJsonBody (common/json_document.h's ParseJsonValue with the rules a
// request needs) is stricter than JSON itself, because a request must mean
// one thing: duplicate keys, nesting deeper than `max_depth`, integers
// outside int64 and numbers that overflow a double (1e999) are refused with
// the path of the offending value; syntax errors and invalid UTF-8 carry the
// line of the error. FieldReader reads one JSON object: each accessor marks
// its field as known and checks its type; Finish() refuses any field nobody
// asked for (with a did-you-mean).
//
// RequestError is what handlers throw for the client's mistakes; the server
// turns it into {"error": code, "detail": ..., "line": ..., "path": ...}
// with its HTTP status.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>

namespace semloc::service {

class RequestError : public std::runtime_error {
 public:
  // `code` is a short machine-readable word ("bad_json", "bad_field", ...);
  // `detail` the sentence for people (it becomes what()).
  RequestError(int status, std::string code, std::string detail, std::string path = "",
               std::optional<int> line = std::nullopt);

  int status() const { return status_; }
  const std::string& code() const { return code_; }
  const std::string& path() const { return path_; }
  const std::optional<int>& line() const { return line_; }

 private:
  int status_;
  std::string code_;
  std::string path_;
  std::optional<int> line_;
};

// "facts" + 2 -> "facts[2]"; "" + "q" -> "q"; "frame" + "t" -> "frame.t".
std::string JoinPath(const std::string& path, std::string_view key);
std::string JoinPath(const std::string& path, size_t index);

// Parses a request body (see the header comment). Throws RequestError 400.
nlohmann::json ParseJsonBody(std::string_view body, int max_depth = 32);

// True when `text` is well-formed UTF-8 (query parameters are not checked by
// the JSON parser).
bool IsValidUtf8(std::string_view text);

// Reads the fields of one JSON object at `path` ("" for the body).
class FieldReader {
 public:
  // Throws RequestError when `object` is not an object.
  FieldReader(const nlohmann::json& object, std::string path);

  // The field, or null when absent.
  const nlohmann::json* Optional(std::string_view name);
  // The field; RequestError "missing (required)" when absent.
  const nlohmann::json& Required(std::string_view name);

  std::string RequiredString(std::string_view name, bool allow_empty = false);
  std::optional<std::string> OptionalString(std::string_view name);
  // A finite number in [lo, hi], or `fallback` when absent.
  double Number(std::string_view name, double fallback, double lo, double hi);
  // An integer in [lo, hi], or `fallback` when absent.
  int64_t Integer(std::string_view name, int64_t fallback, int64_t lo, int64_t hi);
  // true or false, or `fallback` when absent.
  bool Boolean(std::string_view name, bool fallback);
  // An array (any content), or null when absent.
  const nlohmann::json* OptionalArray(std::string_view name);

  // Throws RequestError for the first field no accessor asked for.
  void Finish() const;

  std::string PathOf(std::string_view name) const { return JoinPath(path_, name); }

 private:
  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string, std::less<>> known_;
};

// Value checks for values found elsewhere (array items).
[[noreturn]] void ThrowBadField(const std::string& path, const std::string& what);
// Tells the type of `value` ("a number", ...), for "..., got X" messages.
std::string DescribeType(const nlohmann::json& value);

}  // namespace semloc::service

#include "service/request.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/json_document.h"
#include "common/json_text.h"
#include "common/text.h"

namespace semloc::service {

using nlohmann::json;

RequestError::RequestError(int status, std::string code, std::string detail, std::string path,
                           std::optional<int> line)
    : std::runtime_error(std::move(detail)),
      status_(status),
      code_(std::move(code)),
      path_(std::move(path)),
      line_(line) {}

std::string JoinPath(const std::string& path, std::string_view key) {
  if (path.empty()) return std::string(key);
  return path + "." + std::string(key);
}

std::string JoinPath(const std::string& path, size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

std::string DescribeType(const json& value) { return JsonTypeName(value); }

void ThrowBadField(const std::string& path, const std::string& what) {
  throw RequestError(400, "bad_field", (path.empty() ? "body" : path) + ": " + what, path);
}

json ParseJsonBody(std::string_view body, int max_depth) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos)
    throw RequestError(400, "bad_json", "the request needs a JSON body", "", std::nullopt);
  JsonRules rules;
  rules.root_path = "";
  rules.max_depth = max_depth;
  rules.integers_within_int64 = true;
  json out;
  const std::optional<JsonFailure> failure = ParseJsonValue(body, rules, out);
  if (!failure) return out;
  const std::string& path = failure->path;
  if (failure->kind != JsonFailure::Kind::kSyntax)
    throw RequestError(400, "bad_json", (path.empty() ? "body" : path) + ": " + failure->message,
                       path);
  // "[json.exception.parse_error.101] parse error at line 1, ..." -> "parse error at ..."
  std::string what = failure->message;
  if (size_t close = what.find("] "); what.rfind("[json.exception", 0) == 0 && close != what.npos)
    what = what.substr(close + 2);
  const size_t end = std::min(failure->byte, body.size());
  const int line = 1 + static_cast<int>(std::count(body.begin(), body.begin() + end, '\n'));
  throw RequestError(400, "bad_json", (path.empty() ? "" : path + ": ") + "malformed JSON: " + what,
                     path, line);
}

bool IsValidUtf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    size_t n;
    uint32_t cp;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + n >= s.size()) return false;
    for (size_t k = 1; k <= n; ++k) {
      unsigned char cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    // Overlong forms, surrogates and code points beyond U+10FFFF.
    if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) ||
        (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF)
      return false;
    i += n + 1;
  }
  return true;
}

FieldReader::FieldReader(const json& object, std::string path)
    : object_(object), path_(std::move(path)) {
  if (!object_.is_object()) ThrowBadField(path_, "must be an object, got " + DescribeType(object_));
}

const json* FieldReader::Optional(std::string_view name) {
  known_.emplace(name);
  auto it = object_.find(name);
  return it == object_.end() ? nullptr : &*it;
}

const json& FieldReader::Required(std::string_view name) {
  const json* v = Optional(name);
  if (!v) ThrowBadField(PathOf(name), "missing (required)");
  return *v;
}

std::string FieldReader::RequiredString(std::string_view name, bool allow_empty) {
  const json& v = Required(name);
  if (!v.is_string()) ThrowBadField(PathOf(name), "must be a string, got " + DescribeType(v));
  std::string s = v.get<std::string>();
  if (!allow_empty && s.empty()) ThrowBadField(PathOf(name), "must not be empty");
  return s;
}

std::optional<std::string> FieldReader::OptionalString(std::string_view name) {
  const json* v = Optional(name);
  if (!v) return std::nullopt;
  if (!v->is_string()) ThrowBadField(PathOf(name), "must be a string, got " + DescribeType(*v));
  return v->get<std::string>();
}

double FieldReader::Number(std::string_view name, double fallback, double lo, double hi) {
  const json* v = Optional(name);
  if (!v) return fallback;
  if (!v->is_number()) ThrowBadField(PathOf(name), "must be a number, got " + DescribeType(*v));
  double d = v->get<double>();
  if (!std::isfinite(d) || d < lo || d > hi) {
    ThrowBadField(PathOf(name), "must be a number in [" + json(lo).dump() + ", " + json(hi).dump() +
                                    "], got " + v->dump());
  }
  return d;
}

int64_t FieldReader::Integer(std::string_view name, int64_t fallback, int64_t lo, int64_t hi) {
  const json* v = Optional(name);
  if (!v) return fallback;
  if (!v->is_number_integer())
    ThrowBadField(PathOf(name),
                  "must be an integer, got " + (v->is_number() ? v->dump() : DescribeType(*v)));
  int64_t i = v->get<int64_t>();
  if (i < lo || i > hi) {
    ThrowBadField(PathOf(name), "must be an integer in [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "], got " + std::to_string(i));
  }
  return i;
}

bool FieldReader::Boolean(std::string_view name, bool fallback) {
  const json* v = Optional(name);
  if (!v) return fallback;
  if (!v->is_boolean())
    ThrowBadField(PathOf(name), "must be true or false, got " + DescribeType(*v));
  return v->get<bool>();
}

const json* FieldReader::OptionalArray(std::string_view name) {
  const json* v = Optional(name);
  if (v && !v->is_array()) ThrowBadField(PathOf(name), "must be an array, got " + DescribeType(*v));
  return v;
}

void FieldReader::Finish() const {
  std::vector<std::string> names(known_.begin(), known_.end());
  for (auto it = object_.begin(); it != object_.end(); ++it) {
    if (known_.count(it.key())) continue;
    std::string expected;
    for (const std::string& n : names) expected += (expected.empty() ? "" : ", ") + n;
    ThrowBadField(PathOf(it.key()),
                  "unknown field" + DidYouMean(it.key(), names) + " (expected " + expected + ")");
  }
}

}  // namespace semloc::service

#include "service/request.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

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

namespace {

// Builds the DOM like nlohmann's own parser, but sees each value with its
// path and the lexeme of each number, so it can refuse what JSON allows and
// a request must not (see the header).
class StrictSax {
 public:
  StrictSax(std::string_view text, int max_depth) : text_(text), max_depth_(max_depth) {}

  bool null() { return Put(nullptr); }
  bool boolean(bool v) { return Put(v); }
  bool number_integer(json::number_integer_t v) { return Put(v); }
  bool number_unsigned(json::number_unsigned_t v) {
    if (v > static_cast<json::number_unsigned_t>(std::numeric_limits<int64_t>::max()))
      return Fail(CurrentPath(), "integer out of range (beyond 64-bit signed)");
    return Put(static_cast<int64_t>(v));
  }
  bool number_float(json::number_float_t v, const std::string& lexeme) {
    if (!std::isfinite(v)) return Fail(CurrentPath(), "number out of range: " + Clip(lexeme));
    if (lexeme.find_first_of(".eE") == std::string::npos)
      return Fail(CurrentPath(), "integer out of range (beyond 64-bit signed): " + Clip(lexeme));
    return Put(v);
  }
  bool string(std::string& s) { return Put(std::move(s)); }
  bool binary(json::binary_t&) { return Fail(CurrentPath(), "binary values are not JSON"); }
  bool start_object(size_t) { return Open(json::object()); }
  bool start_array(size_t) { return Open(json::array()); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(std::string& k) {
    Level& top = stack_.back();
    if (top.node->contains(k)) return Fail(JoinPath(PathOfStack(), k), "duplicate field");
    top.key = std::move(k);
    return true;
  }
  bool parse_error(size_t position, const std::string&, const nlohmann::detail::exception& ex) {
    std::string what = ex.what();
    // "[json.exception.parse_error.101] parse error at line 1, ..." -> "parse error at ..."
    if (size_t close = what.find("] "); what.rfind("[json.exception", 0) == 0 && close != what.npos)
      what = what.substr(close + 2);
    size_t end = std::min(position, text_.size());
    int line = 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + end, '\n'));
    // The path of the value being read when the error came (e.g. a number
    // beyond double range is a lexer error).
    std::string path = CurrentPath();
    error_ = RequestError(
        400, "bad_json", (path.empty() ? "" : path + ": ") + "malformed JSON: " + what, path, line);
    return false;
  }

  json& root() { return root_; }
  const std::optional<RequestError>& error() const { return error_; }

 private:
  struct Level {
    json* node;
    std::string key;   // objects: key of the value being read
    size_t index = 0;  // arrays: index of the next value
  };

  static std::string Clip(const std::string& s) {
    return s.size() > 40 ? s.substr(0, 40) + "..." : s;
  }

  // Path of the innermost open container.
  std::string PathOfStack() const {
    std::string path;
    for (size_t i = 0; i + 1 < stack_.size(); ++i) {
      const Level& l = stack_[i];
      path = l.node->is_object() ? JoinPath(path, l.key) : JoinPath(path, l.index - 1);
    }
    return path;
  }
  // Path of the value about to be put into the top container.
  std::string CurrentPath() const {
    if (stack_.empty()) return "";
    const Level& top = stack_.back();
    std::string base = PathOfStack();
    return top.node->is_object() ? JoinPath(base, top.key) : JoinPath(base, top.index);
  }

  // Places `value` in the current container; returns its address.
  json* Place(json value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    Level& top = stack_.back();
    if (top.node->is_object()) return &((*top.node)[top.key] = std::move(value));
    top.index++;
    top.node->push_back(std::move(value));
    return &top.node->back();
  }
  bool Put(json value) {
    Place(std::move(value));
    return true;
  }
  bool Open(json container) {
    if (static_cast<int>(stack_.size()) >= max_depth_)
      return Fail(CurrentPath(), "nested deeper than " + std::to_string(max_depth_) + " levels");
    json* node = Place(std::move(container));
    stack_.push_back({node, "", 0});
    return true;
  }
  bool Close() {
    stack_.pop_back();
    return true;
  }
  bool Fail(const std::string& path, const std::string& what) {
    error_ = RequestError(400, "bad_json", (path.empty() ? "body" : path) + ": " + what, path);
    return false;
  }

  std::string_view text_;
  int max_depth_;
  json root_;
  std::vector<Level> stack_;
  std::optional<RequestError> error_;
};

}  // namespace

json ParseJsonBody(std::string_view body, int max_depth) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos)
    throw RequestError(400, "bad_json", "the request needs a JSON body", "", std::nullopt);
  StrictSax sax(body, max_depth);
  bool ok = json::sax_parse(body, &sax, json::input_format_t::json, true, false);
  if (!ok || sax.error()) {
    if (sax.error()) throw *sax.error();
    throw RequestError(400, "bad_json", "malformed JSON", "", std::nullopt);
  }
  return std::move(sax.root());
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

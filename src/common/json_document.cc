#include "common/json_document.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <regex>
#include <utility>
#include <vector>

#include "common/error.h"

namespace semloc {

using json = nlohmann::json;

// nlohmann reports the byte offset of the last character read; turn it into
// the 1-based line and column a text editor shows.
SourceLocation LocationOfByte(const std::string& text, const std::string& file, size_t byte) {
  SourceLocation loc{file, 1, 1};
  size_t end = std::min(byte > 0 ? byte - 1 : 0, text.size());
  for (size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++loc.line;
      loc.column = 1;
    } else {
      ++loc.column;
    }
  }
  return loc;
}

namespace {

// Builds the document through nlohmann's SAX interface rather than
// json::parse so that (a) every error, number overflow included, arrives with
// its byte position, (b) a key repeated within one object — which
// json::parse silently resolves to the last value — is reported, and (c)
// each value is seen with its path, for the rules' limits.
class DocumentBuilder {
 public:
  using string_t = json::string_t;

  explicit DocumentBuilder(const JsonRules& rules) : rules_(rules) {}

  bool null() { return Value(nullptr); }
  bool boolean(bool v) { return Value(v); }
  bool number_integer(json::number_integer_t v) { return Value(v); }
  bool number_unsigned(json::number_unsigned_t v) {
    if (rules_.integers_within_int64 &&
        v > static_cast<json::number_unsigned_t>(std::numeric_limits<int64_t>::max()))
      return Fail(JsonFailure::Kind::kNumberRange, CurrentPath(),
                  "integer out of range (beyond 64-bit signed)");
    return Value(v);
  }
  bool number_float(json::number_float_t v, const string_t& lexeme) {
    if (!std::isfinite(v))
      return Fail(JsonFailure::Kind::kNumberRange, CurrentPath(),
                  "number out of range: " + Clip(lexeme));
    if (rules_.integers_within_int64 && lexeme.find_first_of(".eE") == std::string::npos)
      return Fail(JsonFailure::Kind::kNumberRange, CurrentPath(),
                  "integer out of range (beyond 64-bit signed): " + Clip(lexeme));
    return Value(v);
  }
  bool string(string_t& v) { return Value(std::move(v)); }
  bool binary(json::binary_t& v) { return Value(json::binary(std::move(v))); }
  bool start_object(std::size_t) { return Open(json::object()); }
  bool start_array(std::size_t) { return Open(json::array()); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(string_t& k) {
    Open_& top = open_.back();
    if (top.value->contains(k))
      return Fail(JsonFailure::Kind::kDuplicateKey, Key(ContainerPath(), k),
                  "key given twice in one object");
    top.key = std::move(k);
    return true;
  }
  bool parse_error(std::size_t byte, const std::string&, const json::exception& e) {
    failure_ = JsonFailure{JsonFailure::Kind::kSyntax, CurrentPath(), byte, e.what()};
    return false;
  }

  json& root() { return root_; }
  const std::optional<JsonFailure>& failure() const { return failure_; }

 private:
  struct Open_ {
    json* value;
    std::string key;  // an object's: the key of the value being read
  };

  static std::string Clip(const std::string& s) {
    return s.size() > 40 ? s.substr(0, 40) + "..." : s;
  }
  static std::string Key(const std::string& path, const std::string& key) {
    if (key.empty()) return path;  // no key read yet: the object's own path
    return path.empty() ? key : path + "." + key;
  }
  // Appends the step from level `l` to the value read in it: `next` for the
  // value about to be inserted, else the one inserted last (an open
  // container). In place, so that a path of n levels costs O(n), not O(n^2).
  static void AppendStep(std::string& path, const Open_& l, bool next) {
    if (l.value->is_array()) {
      path += "[" + std::to_string(l.value->size() - (next ? 0 : 1)) + "]";
    } else if (!l.key.empty()) {
      if (!path.empty()) path += '.';
      path += l.key;
    }
  }
  // Paths are built only for a failure: a document of many containers
  // costs none.
  std::string ContainerPath() const {
    std::string path = rules_.root_path;
    for (size_t i = 0; i + 1 < open_.size(); ++i) AppendStep(path, open_[i], false);
    return path;
  }
  // The path of the value the parser is about to insert.
  std::string CurrentPath() const {
    if (open_.empty()) return rules_.root_path;
    std::string path = ContainerPath();
    AppendStep(path, open_.back(), true);
    return path;
  }
  // Inserts v where the parser stands; returns it.
  json* Insert(json v) {
    if (open_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Open_& top = open_.back();
    if (top.value->is_array()) {
      top.value->push_back(std::move(v));
      return &top.value->back();
    }
    json& slot = (*top.value)[top.key];
    slot = std::move(v);
    return &slot;
  }
  bool Value(json v) {
    Insert(std::move(v));
    return true;
  }
  bool Open(json v) {
    if (rules_.max_depth && static_cast<int>(open_.size()) >= *rules_.max_depth)
      return Fail(JsonFailure::Kind::kTooDeep, CurrentPath(),
                  "nested deeper than " + std::to_string(*rules_.max_depth) + " levels");
    json* where = Insert(std::move(v));
    open_.push_back({where, ""});
    return true;
  }
  bool Close() {
    open_.pop_back();
    return true;
  }
  bool Fail(JsonFailure::Kind kind, std::string path, std::string message) {
    failure_ = JsonFailure{kind, std::move(path), 0, std::move(message)};
    return false;
  }

  const JsonRules& rules_;
  json root_;
  std::vector<Open_> open_;
  std::optional<JsonFailure> failure_;
};

}  // namespace

std::optional<JsonFailure> ParseJsonValue(std::string_view text, const JsonRules& rules,
                                          json& out) {
  DocumentBuilder builder(rules);
  if (json::sax_parse(text, &builder) && !builder.failure()) {
    out = std::move(builder.root());
    return std::nullopt;
  }
  // sax_parse stops at the first false; a false without a failure recorded
  // cannot happen, but is still a syntax error rather than a value.
  return builder.failure()
             ? builder.failure()
             : JsonFailure{JsonFailure::Kind::kSyntax, rules.root_path, 0, "parse error"};
}

json ParseJsonDocument(const std::string& text, const std::string& file, const std::string& help,
                       int line) {
  json out;
  JsonRules rules;
  rules.max_depth = kMaxDocumentDepth;
  const std::optional<JsonFailure> failure = ParseJsonValue(text, rules, out);
  if (!failure) return out;
  if (failure->kind != JsonFailure::Kind::kSyntax) {
    // A path 256 levels deep is 768 characters of "[0]": its start says where.
    const std::string path =
        failure->path.size() > 80 ? failure->path.substr(0, 60) + "..." : failure->path;
    ThrowInput((line > 0 ? file + ":" + std::to_string(line) : file) + ": " + path + ": " +
               failure->message);
  }
  // what(): "[json.exception.parse_error.101] parse error at line 1, column 2: <cause>"
  static const std::regex prefix(
      R"(^\[json\.exception\.[a-z_]+\.\d+\] (parse error)?( at line \d+, column \d+)?:? ?)");
  Diagnostic d;
  d.location = LocationOfByte(text, file, failure->byte);
  d.message = "invalid JSON: " + std::regex_replace(failure->message, prefix, "");
  d.help = help;
  std::string rendered;
  if (line > 0) {
    d.location.line = line;  // text is that one line: no excerpt
    rendered = d.Render({});
  } else {
    rendered = d.Render(text);
  }
  if (!rendered.empty() && rendered.back() == '\n') rendered.pop_back();
  ThrowInput(rendered);
}

}  // namespace semloc

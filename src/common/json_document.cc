#include "common/json_document.h"

#include <algorithm>
#include <regex>
#include <utility>
#include <vector>

#include "common/error.h"

namespace semloc {

using json = nlohmann::json;

namespace {

std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

}  // namespace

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
// its byte position, and (b) a key repeated within one object — which
// json::parse silently resolves to the last value — is reported.
class DocumentBuilder {
 public:
  using string_t = json::string_t;

  bool null() { return Value(nullptr); }
  bool boolean(bool v) { return Value(v); }
  bool number_integer(json::number_integer_t v) { return Value(v); }
  bool number_unsigned(json::number_unsigned_t v) { return Value(v); }
  bool number_float(json::number_float_t v, const string_t&) { return Value(v); }
  bool string(string_t& v) { return Value(std::move(v)); }
  bool binary(json::binary_t& v) { return Value(json::binary(std::move(v))); }
  bool start_object(std::size_t) { return Open(json::object()); }
  bool start_array(std::size_t) { return Open(json::array()); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(string_t& k) {
    if (open_.back().value->contains(k)) {
      duplicate_path_ = open_.back().path + "." + k;
      return false;
    }
    key_ = std::move(k);
    return true;
  }
  bool parse_error(std::size_t byte, const std::string&, const json::exception& e) {
    error_byte_ = byte;
    error_ = e.what();
    return false;
  }

  json& root() { return root_; }
  const std::string& duplicate_path() const { return duplicate_path_; }
  const std::string& error() const { return error_; }
  size_t error_byte() const { return error_byte_; }

 private:
  struct Open_ {
    json* value;
    std::string path;
  };
  // Inserts v where the parser stands; returns it and its JSON path.
  std::pair<json*, std::string> Insert(json v) {
    if (open_.empty()) {
      root_ = std::move(v);
      return {&root_, "$"};
    }
    Open_& top = open_.back();
    if (top.value->is_array()) {
      top.value->push_back(std::move(v));
      return {&top.value->back(), Index(top.path, top.value->size() - 1)};
    }
    json& slot = (*top.value)[key_];
    slot = std::move(v);
    return {&slot, top.path + "." + key_};
  }
  bool Value(json v) {
    Insert(std::move(v));
    return true;
  }
  bool Open(json v) {
    auto [where, path] = Insert(std::move(v));
    open_.push_back({where, std::move(path)});
    return true;
  }
  bool Close() {
    open_.pop_back();
    return true;
  }

  json root_;
  std::vector<Open_> open_;
  std::string key_;
  std::string duplicate_path_;
  std::string error_;
  size_t error_byte_ = 0;
};

}  // namespace

json ParseJsonDocument(const std::string& text, const std::string& file, const std::string& help,
                       int line) {
  DocumentBuilder builder;
  if (json::sax_parse(text, &builder)) return std::move(builder.root());
  if (!builder.duplicate_path().empty())
    ThrowInput((line > 0 ? file + ":" + std::to_string(line) : file) + ": " +
               builder.duplicate_path() + ": key given twice in one object");
  // what(): "[json.exception.parse_error.101] parse error at line 1, column 2: <cause>"
  static const std::regex prefix(
      R"(^\[json\.exception\.[a-z_]+\.\d+\] (parse error)?( at line \d+, column \d+)?:? ?)");
  Diagnostic d;
  d.location = LocationOfByte(text, file, builder.error_byte());
  d.message = "invalid JSON: " + std::regex_replace(builder.error(), prefix, "");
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

#include "vision/model_text.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <utility>
#include <vector>

#include "common/error.h"

namespace semloc::vision {
namespace {

constexpr std::string_view kTag = "!!binary";
constexpr size_t kHeaderSize = 24;  // OpenCV's base64 header: the type, space-padded

std::string At(const std::string& path, int line) { return path + ":" + std::to_string(line); }

[[noreturn]] void BadBlock(const std::string& path, int line, const std::string& what) {
  ThrowBadModel(At(path, line), "a base64 block " + what);
}

int Base64Value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// Strict base64 (RFC 4648, padded); nullopt when `s` is not.
std::optional<std::vector<uint8_t>> DecodeBase64(std::string_view s) {
  if (s.size() % 4 != 0) return std::nullopt;
  std::vector<uint8_t> out;
  out.reserve(s.size() / 4 * 3);
  for (size_t i = 0; i < s.size(); i += 4) {
    const bool last = i + 4 == s.size();
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = s[i + k];
      if (c == '=' && last && k >= 2) {
        v[k] = 0;
        ++pad;
        continue;
      }
      if (pad > 0) return std::nullopt;  // a character after '='
      v[k] = Base64Value(c);
      if (v[k] < 0) return std::nullopt;
    }
    const uint32_t n = (v[0] << 18) | (v[1] << 12) | (v[2] << 6) | v[3];
    out.push_back(static_cast<uint8_t>(n >> 16));
    if (pad < 2) out.push_back(static_cast<uint8_t>(n >> 8));
    if (pad < 1) out.push_back(static_cast<uint8_t>(n));
  }
  return out;
}

template <typename T>
T Element(const uint8_t* p) {  // little-endian, as OpenCV writes them
  uint8_t bytes[sizeof(T)];
  for (size_t i = 0; i < sizeof(T); ++i) bytes[i] = p[i];
  if constexpr (std::endian::native == std::endian::big)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

// A real as FileStorage writes one: enough digits to read back the same
// value, and its spellings of the non-finite ones.
void AppendReal(double v, int digits, std::string& out) {
  if (std::isnan(v)) {
    out += ".Nan";
  } else if (std::isinf(v)) {
    out += v > 0 ? ".Inf" : "-.Inf";
  } else {
    char buffer[40];
    const int n = std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
    out.append(buffer, n > 0 ? static_cast<size_t>(n) : 0);
    // "1" would read back as an integer; FileStorage wants reals to look real.
    if (std::strpbrk(buffer, ".eE") == nullptr) out += ".";
  }
}

// The flow list of a decoded block (header and elements).
std::string ValuesOf(const std::vector<uint8_t>& bytes, const std::string& path, int line) {
  if (bytes.size() < kHeaderSize) BadBlock(path, line, "is shorter than its header");
  std::string type(reinterpret_cast<const char*>(bytes.data()), kHeaderSize);
  while (!type.empty() && (type.back() == ' ' || type.back() == '\0')) type.pop_back();
  size_t digits = 0;
  while (digits < type.size() && type[digits] >= '0' && type[digits] <= '9') ++digits;
  if (type.size() != digits + 1)
    BadBlock(path, line, "must name one element type (u, c, w, s, i, f or d) in its header");
  const char t = type.back();
  size_t size = 0;
  switch (t) {
    case 'u':
    case 'c':
      size = 1;
      break;
    case 'w':
    case 's':
      size = 2;
      break;
    case 'i':
    case 'f':
      size = 4;
      break;
    case 'd':
      size = 8;
      break;
    default:
      BadBlock(path, line, "names the unknown element type '" + std::string(1, t) + "'");
  }
  const size_t data = bytes.size() - kHeaderSize;
  if (data % size != 0)
    BadBlock(path, line,
             "holds a part of an element (" + std::to_string(data) + " bytes of " +
                 std::to_string(size) + "-byte elements)");
  std::string out = "[";
  for (size_t at = kHeaderSize; at < bytes.size(); at += size) {
    if (at > kHeaderSize) out += ", ";
    const uint8_t* p = bytes.data() + at;
    switch (t) {
      case 'u':
        out += std::to_string(p[0]);
        break;
      case 'c':
        out += std::to_string(static_cast<int8_t>(p[0]));
        break;
      case 'w':
        out += std::to_string(Element<uint16_t>(p));
        break;
      case 's':
        out += std::to_string(Element<int16_t>(p));
        break;
      case 'i':
        out += std::to_string(Element<int32_t>(p));
        break;
      case 'f':
        AppendReal(Element<float>(p), 9, out);
        break;
      default:
        AppendReal(Element<double>(p), 17, out);
    }
  }
  return out + "]";
}

size_t Indent(std::string_view line) {
  size_t n = 0;
  while (n < line.size() && line[n] == ' ') ++n;
  return n;
}

std::string_view TrimRight(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

// The layout of the block YAML FileStorage writes for a model, line by line
// (model_text.h). OpenCV's parser can be handed nothing else: it looped
// forever on a few misplaced lines, "%YAML:1.\n t:f\nAAA-\na", and on a tag
// inside a string (tools/fuzz/regressions/object_model).
class ModelLayout {
 public:
  explicit ModelLayout(const std::string& path) : path_(path) {}

  // Checks line `number` (1-based; line 1 is the %YAML one). True when it
  // is a matrix's "data: !!binary |", whose block the caller then decodes.
  bool Line(std::string_view line, int number) {
    const std::string_view body = TrimRight(line);
    if (number == 1 || body.empty() || (number == 2 && body == "---")) return false;
    const size_t indent = Indent(body);
    if (indent == 0) {
      End();
      const std::string_view value = Value(body, "a top-level line", number);
      if (value == "!!opencv-matrix") {
        matrix_line_ = number;
        field_indent_ = 0;
        next_field_ = 0;
        return false;
      }
      // A number or a name: all a model holds (its label is a class,
      // map::IsClassLabel), and nothing a YAML parser reads as more.
      if (value.find_first_not_of(kNameCharacters) != std::string_view::npos)
        Bad(number,
            "a top-level value must be a number, a name (letters, digits, _ . + -) or "
            "!!opencv-matrix");
      return false;
    }
    if (matrix_line_ == 0) Bad(number, "an indented line outside a matrix");
    if (field_indent_ == 0) field_indent_ = indent;
    if (indent > field_indent_) {
      if (!in_data_) Bad(number, "an indented line that continues no matrix data");
      NumberList(body.substr(indent), number);
      return false;
    }
    if (indent < field_indent_) Bad(number, "a matrix's fields must be indented alike");
    in_data_ = false;
    const std::string_view field = body.substr(indent);
    const std::string_view value = Value(field, "a matrix's field", number);
    const std::string_view key = field.substr(0, field.find(':'));
    if (next_field_ >= kFields.size() || key != kFields[next_field_])
      Bad(number, "a matrix's fields are rows:, cols:, dt: and data:, in that order, not " +
                      std::string(key) + ": here");
    ++next_field_;
    if (key == "rows") {
      rows_ = WholeNumber(key, value, number);
    } else if (key == "cols") {
      cols_ = WholeNumber(key, value, number);
      CheckElements(1, number);
    } else if (key == "dt") {
      // OpenCV's type names, with an optional channel count; models use f and u.
      const bool channels = value.size() == 2 && value[0] >= '1' && value[0] <= '4';
      if (value.size() != 1 + (channels ? 1 : 0) ||
          std::string_view("ucwsifd").find(value.back()) == std::string_view::npos)
        Bad(number,
            "a matrix's dt must be an element type (u, c, w, s, i, f or d, with up to 4 "
            "channels)");
      CheckElements(channels ? value[0] - '0' : 1, number);
    } else if (value.starts_with(kTag)) {  // data
      if (value != "!!binary |")
        Bad(number, "a base64 block must be '!!binary |' at the end of its line");
      return true;  // its lines are the block's (decoded by the caller)
    } else {
      if (!value.starts_with("[")) Bad(number, "a matrix's data must be a list or a base64 block");
      NumberList(value, number);
      in_data_ = true;
    }
    return false;
  }

  // After the last line: the last matrix must be whole.
  void End() {
    if (matrix_line_ > 0 && next_field_ < kFields.size())
      Bad(matrix_line_, "a matrix needs rows:, cols:, dt: and data:");
    matrix_line_ = 0;
    in_data_ = false;
  }

 private:
  static constexpr std::array<std::string_view, 4> kFields = {"rows", "cols", "dt", "data"};
  // A key's characters; a name (a top-level value) may also hold . + -.
  static constexpr std::string_view kNameCharacters =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.+-";
  static constexpr std::string_view kKeyCharacters =
      kNameCharacters.substr(0, kNameCharacters.size() - 3);

  [[noreturn]] void Bad(int number, const std::string& what) const {
    ThrowBadModel(At(path_, number), what);
  }

  // A flow list's text, or a line of it: numbers as FileStorage writes them
  // (.Nan, .Inf), commas, brackets.
  void NumberList(std::string_view text, int number) const {
    if (text.find_first_not_of("0123456789+-.eE, []NaInf") != std::string_view::npos)
      Bad(number, "a matrix's data must be a list of numbers");
  }

  // The value of "key: value" (key of letters, digits and '_'; the value
  // starts right after ": ").
  std::string_view Value(std::string_view body, const char* what, int number) const {
    const size_t colon = body.find(": ");
    const std::string_view key = body.substr(0, colon);
    if (colon == std::string_view::npos || key.empty() ||
        key.find_first_not_of(kKeyCharacters) != std::string_view::npos ||
        body.size() == colon + 2 || body[colon + 2] == ' ')
      Bad(number, std::string(what) + " must be 'key: value'");
    return body.substr(colon + 2);
  }

  long long WholeNumber(std::string_view key, std::string_view value, int number) const {
    if (value.empty() || value.size() > 9 ||
        value.find_first_not_of("0123456789") != std::string_view::npos)
      Bad(number, "a matrix's " + std::string(key) + " must be a whole number");
    return std::stoll(std::string(value));
  }

  // OpenCV reserves a matrix's memory from its sizes before it reads the
  // data. rows and cols have at most 9 digits: the product fits.
  void CheckElements(int channels, int number) const {
    if (rows_ * cols_ * channels <= kMaxMatrixElements) return;
    Bad(number, "a matrix of " + std::to_string(rows_) + " x " + std::to_string(cols_) +
                    (channels > 1 ? " x " + std::to_string(channels) + " channels" : "") +
                    " is larger than any model (at most " + std::to_string(kMaxMatrixElements) +
                    " elements)");
  }

  const std::string& path_;
  int matrix_line_ = 0;      // of the open matrix's "key: !!opencv-matrix"; 0: none
  size_t field_indent_ = 0;  // of the matrix's fields; 0 until its first
  size_t next_field_ = 0;    // index in kFields
  bool in_data_ = false;     // the last field was a flow list's "data:"
  long long rows_ = 0, cols_ = 0;
};

}  // namespace

void ThrowBadModel(const std::string& where, const std::string& what) {
  ThrowInput(where + ": not a valid object model: " + what +
             " (retrain it with `semloc models train`)");
}

std::string ModelTextForOpenCv(std::string_view text, const std::string& path) {
  // The directive FileStorage writes, "%YAML:1.0" (YAML's own "%YAML 1.x" too).
  const std::string_view first = TrimRight(text.substr(0, text.find('\n')));
  if (!text.starts_with("%YAML"))
    ThrowBadModel(At(path, 1), "it must start with %YAML (FileStorage YAML)");
  if (first.size() != 9 || (first[5] != ':' && first[5] != ' ') || first.substr(6, 2) != "1." ||
      first[8] < '0' || first[8] > '9')
    ThrowBadModel(At(path, 1), "its first line must be %YAML:1.0");
  std::vector<std::string_view> lines;
  for (size_t at = 0; at <= text.size();) {
    size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    lines.push_back(text.substr(at, end - at));
    at = end + 1;
  }
  ModelLayout layout(path);
  std::string out;
  out.reserve(text.size() * 2);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = lines[i];
    const int number = static_cast<int>(i) + 1;
    if (!layout.Line(line, number)) {
      out += line;
      if (i + 1 < lines.size()) out += '\n';
      continue;
    }
    // The block: the lines below indented deeper than this one.
    std::string base64;
    size_t next = i + 1;
    for (; next < lines.size(); ++next) {
      const std::string_view body = TrimRight(lines[next]);
      if (body.empty() || Indent(body) <= Indent(line)) break;
      base64 += body.substr(Indent(body));
    }
    const std::optional<std::vector<uint8_t>> bytes = DecodeBase64(base64);
    if (!bytes) BadBlock(path, number, "is not base64 (RFC 4648, padded)");
    out += line.substr(0, line.find(kTag));
    out += ValuesOf(*bytes, path, number);
    out += '\n';
    i = next - 1;
  }
  layout.End();
  return out;
}

}  // namespace semloc::vision

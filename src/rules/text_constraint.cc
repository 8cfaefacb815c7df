#include "rules/text_constraint.h"

#include <re2/re2.h>

namespace semloc::rules {
namespace {

RE2::Options PatternOptions() {
  RE2::Options options;
  options.set_log_errors(false);  // the caller reports, with the rule's location
  // Bytes, as Soufflé's std::regex reads a symbol: '.' is one byte of any
  // text, UTF-8 or not.
  options.set_encoding(RE2::Options::EncodingLatin1);
  options.set_max_mem(kMaxPatternBytes);
  return options;
}

std::unique_ptr<RE2> Compile(std::string_view pattern) {
  return std::make_unique<RE2>(re2::StringPiece(pattern.data(), pattern.size()), PatternOptions());
}

}  // namespace

std::optional<std::string> PatternError(std::string_view pattern) {
  std::unique_ptr<RE2> re = Compile(pattern);
  if (re->ok()) return std::nullopt;
  return re->error();
}

bool TextContains(std::string_view part, std::string_view text) {
  return text.find(part) != std::string_view::npos;
}

TextPatterns::TextPatterns() = default;
TextPatterns::~TextPatterns() = default;

bool TextPatterns::Matches(uint64_t key, std::string_view pattern, std::string_view text) {
  auto it = compiled_.find(key);
  if (it == compiled_.end()) {
    if (compiled_.size() >= kMaxCached) compiled_.clear();
    it = compiled_.emplace(key, Compile(pattern)).first;
  }
  const RE2& re = *it->second;
  return re.ok() && RE2::FullMatch(re2::StringPiece(text.data(), text.size()), re);
}

}  // namespace semloc::rules

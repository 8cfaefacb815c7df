#include "kb/fact_loader.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "common/diagnostic.h"
#include "common/error.h"
#include "common/json_document.h"
#include "common/text.h"

namespace semloc::kb {
namespace {

namespace fs = std::filesystem;

// One value as read, before it is checked against a column type.
struct RawValue {
  // kText: a facts-file field; kBigInteger: a JSON integer from 2^63 up (its
  // bits in `integer`), which only an unsigned column holds.
  enum class Kind { kString, kInteger, kBigInteger, kReal, kText };
  Kind kind = Kind::kText;
  std::string text;  // kString, kText
  int64_t integer = 0;
  double real = 0;
  int column = 0;  // 1-based byte column in the line, 0 when unknown
};

struct RawFact {
  std::string relation;
  std::vector<RawValue> values;
  int line = 0;
};

[[noreturn]] void Fail(const std::string& file, int line, int column, const std::string& message) {
  ThrowInput(SourceLocation{file, line, column}.ToString() + ": " + message);
}

bool IsIdentifier(std::string_view name) {
  if (name.empty() || (name[0] >= '0' && name[0] <= '9')) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

// A plain name, or a qualified one (`g.path`: relation path of component
// instance g): identifiers joined by single dots.
bool IsRelationName(std::string_view name) {
  while (true) {
    const size_t dot = name.find('.');
    if (!IsIdentifier(name.substr(0, dot))) return false;
    if (dot == std::string_view::npos) return true;
    name.remove_prefix(dot + 1);
  }
}

void CheckRelationName(const std::string& name, const std::string& file, int line) {
  if (!IsRelationName(name)) {
    Fail(file, line, 0,
         "'" + name +
             "' is not a valid relation name (letters, digits and _, not starting with "
             "a digit; a component instance's relation as instance.name)");
  }
}

std::optional<int64_t> ParseInteger(std::string_view text) {
  int64_t v = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<uint64_t> ParseUnsigned(std::string_view text) {
  uint64_t v = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

// Any decimal float from_chars accepts, including inf and nan.
std::optional<double> ParseReal(std::string_view text) {
  double v = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

// Whether an undeclared facts column may be inferred as float: it must look
// numeric, so that symbols such as "inf" or "nan" stay symbols.
bool LooksNumeric(std::string_view text) {
  return !text.empty() &&
         ((text[0] >= '0' && text[0] <= '9') || text[0] == '-' || text[0] == '.') &&
         ParseReal(text).has_value();
}

std::string Describe(const RawValue& v) {
  switch (v.kind) {
    case RawValue::Kind::kString:
      return "the string \"" + v.text + "\"";
    case RawValue::Kind::kInteger:
      return "the integer " + std::to_string(v.integer);
    case RawValue::Kind::kBigInteger:
      return "the integer " + std::to_string(static_cast<uint64_t>(v.integer));
    case RawValue::Kind::kReal:
      return "the number " + nlohmann::json(v.real).dump();
    case RawValue::Kind::kText:
      return "'" + v.text + "'";
  }
  return {};
}

std::string ColumnName(const Relation& r, size_t i) {
  return "column " + std::to_string(i + 1) + " (" + r.attribute_names()[i] + ": " +
         std::string(ColumnTypeName(r.types()[i])) + ") of '" + r.name() + "'";
}

// Converts `v` to a word of column `i` of `r`, or fails naming the place.
Word ToWord(Database& db, const Relation& r, size_t i, const RawValue& v, const std::string& file,
            int line) {
  const ColumnType type = r.types()[i];
  auto clash = [&](const char* expected) -> Word {
    Fail(file, line, v.column,
         ColumnName(r, i) + " expects " + expected + ", found " + Describe(v));
  };
  switch (type) {
    case ColumnType::kSymbol:
      if (v.kind == RawValue::Kind::kString || v.kind == RawValue::Kind::kText) {
        return FromSymbol(db.symbols().Intern(v.text));
      }
      return clash("a symbol (a JSON string)");
    case ColumnType::kNumber:
      if (v.kind == RawValue::Kind::kInteger) return FromNumber(v.integer);
      if (v.kind == RawValue::Kind::kText) {
        if (auto n = ParseInteger(v.text)) return FromNumber(*n);
      }
      return clash("a number (a 64-bit integer)");
    case ColumnType::kUnsigned:
      if (v.kind == RawValue::Kind::kInteger && v.integer >= 0) return FromUnsigned(v.integer);
      if (v.kind == RawValue::Kind::kBigInteger) return FromNumber(v.integer);  // the bits
      if (v.kind == RawValue::Kind::kText) {
        if (auto n = ParseUnsigned(v.text)) return FromUnsigned(*n);
      }
      return clash("an unsigned (a 64-bit integer >= 0)");
    case ColumnType::kFloat:
      if (v.kind == RawValue::Kind::kReal) return FromFloat(v.real);
      if (v.kind == RawValue::Kind::kInteger) return FromFloat(static_cast<double>(v.integer));
      if (v.kind == RawValue::Kind::kBigInteger)
        return FromFloat(static_cast<double>(static_cast<uint64_t>(v.integer)));
      if (v.kind == RawValue::Kind::kText) {
        if (auto d = ParseReal(v.text)) return FromFloat(*d);
      }
      return clash("a float");
  }
  return clash("a value");
}

// The type a first-seen relation's column gets from all its values; a JSON
// column holding both strings and numbers is an error at the first value
// that disagrees with the earlier ones.
std::vector<ColumnType> InferTypes(const std::vector<const RawFact*>& facts,
                                   const std::string& file) {
  const size_t arity = facts.front()->values.size();
  std::vector<ColumnType> types(arity, ColumnType::kNumber);
  for (size_t c = 0; c < arity; ++c) {
    bool any_text_symbol = false, any_real = false, any_string = false, any_json_number = false;
    for (const RawFact* f : facts) {
      const RawValue& v = f->values[c];
      switch (v.kind) {
        case RawValue::Kind::kString:
          if (any_json_number) {
            Fail(file, f->line, v.column,
                 "column " + std::to_string(c + 1) + " of '" + f->relation +
                     "' held numbers on earlier lines, found " + Describe(v));
          }
          any_string = true;
          break;
        case RawValue::Kind::kBigInteger:
          Fail(file, f->line, v.column,
               "argument " + std::to_string(c + 1) + " (" + Describe(v).substr(12) +
                   ") is out of range for a number (64-bit signed integer)\nhelp: declare '" +
                   f->relation + "' with an unsigned or float attribute for it");
        case RawValue::Kind::kInteger:
        case RawValue::Kind::kReal:
          if (any_string) {
            Fail(file, f->line, v.column,
                 "column " + std::to_string(c + 1) + " of '" + f->relation +
                     "' held symbols on earlier lines, found " + Describe(v));
          }
          any_json_number = true;
          any_real = any_real || v.kind == RawValue::Kind::kReal;
          break;
        case RawValue::Kind::kText:
          if (ParseInteger(v.text)) break;
          if (LooksNumeric(v.text)) {
            any_real = true;
          } else {
            any_text_symbol = true;
          }
          break;
      }
    }
    types[c] = any_string || any_text_symbol ? ColumnType::kSymbol
               : any_real                    ? ColumnType::kFloat
                                             : ColumnType::kNumber;
  }
  return types;
}

void AddToReport(LoadReport& report, const std::string& relation, bool is_new) {
  auto it = std::find_if(report.relations.begin(), report.relations.end(),
                         [&](const LoadReport::Entry& e) { return e.relation == relation; });
  if (it == report.relations.end()) {
    report.relations.push_back({relation, 0, 0});
    it = report.relations.end() - 1;
  }
  (is_new ? it->new_tuples : it->duplicates) += 1;
}

// Declares (from the whole input) or checks each relation, then inserts.
LoadReport InsertFacts(Database& db, const std::string& file, const std::vector<RawFact>& facts) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const RawFact*>> by_relation;
  for (const RawFact& f : facts) {
    auto& list = by_relation[f.relation];
    if (list.empty()) order.push_back(f.relation);
    list.push_back(&f);
  }
  for (const std::string& name : order) {
    const auto& list = by_relation[name];
    const Relation* declared = db.Find(name);
    const size_t arity = declared ? declared->arity() : list.front()->values.size();
    for (const RawFact* f : list) {
      if (f->values.size() == arity) continue;
      if (declared) {
        Fail(file, f->line, 0,
             "relation '" + name + "' has arity " + std::to_string(arity) + ", found " +
                 std::to_string(f->values.size()) + " values");
      }
      Fail(file, f->line, 0,
           "relation '" + name + "' has " + std::to_string(arity) + " values on line " +
               std::to_string(list.front()->line) + " but " + std::to_string(f->values.size()) +
               " here");
    }
    if (!declared) db.Declare(name, InferTypes(list, file));
  }
  LoadReport report;
  report.files.push_back(file);
  std::vector<Word> tuple;
  for (const RawFact& f : facts) {
    Relation& r = *db.Find(f.relation);
    tuple.resize(r.arity());
    for (size_t i = 0; i < r.arity(); ++i) tuple[i] = ToWord(db, r, i, f.values[i], file, f.line);
    AddToReport(report, f.relation, r.Insert(tuple));
  }
  return report;
}

// Calls fn(line_number, line) for each line, without "\n" or a final "\r".
template <typename Fn>
void ForEachLine(std::string_view text, Fn&& fn) {
  int number = 0;
  while (!text.empty()) {
    const size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    fn(++number, line);
  }
}

std::vector<RawFact> ParseJsonLines(const std::string& file, std::string_view text) {
  std::vector<RawFact> facts;
  ForEachLine(text, [&](int number, std::string_view line) {
    if (line.find_first_not_of(" \t") == std::string_view::npos) return;
    const nlohmann::json j =
        ParseJsonDocument(std::string(line), file,
                          "each line is one fact {\"relation\": ..., \"args\": [...]}", number);
    if (!j.is_object()) {
      Fail(file, number, 1,
           "expected an object {\"relation\": ..., \"args\": [...]}, found " +
               std::string(j.type_name()));
    }
    for (const auto& [key, value] : j.items()) {
      if (key != "relation" && key != "args") {
        Fail(file, number, 0, "unknown key \"" + key + "\"; a fact has \"relation\" and \"args\"");
      }
    }
    auto relation = j.find("relation");
    auto args = j.find("args");
    if (relation == j.end() || !relation->is_string()) {
      Fail(file, number, 0, "a fact needs \"relation\": a string naming its relation");
    }
    if (args == j.end() || !args->is_array()) {
      Fail(file, number, 0, "a fact needs \"args\": an array of its values");
    }
    RawFact fact;
    fact.relation = relation->get<std::string>();
    fact.line = number;
    CheckRelationName(fact.relation, file, number);
    for (size_t i = 0; i < args->size(); ++i) {
      const auto& a = (*args)[i];
      RawValue v;
      if (a.is_string()) {
        v.kind = RawValue::Kind::kString;
        v.text = a.get<std::string>();
      } else if (a.is_number_unsigned()) {
        const auto u = a.get<uint64_t>();
        v.kind = u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())
                     ? RawValue::Kind::kBigInteger
                     : RawValue::Kind::kInteger;
        v.integer = static_cast<int64_t>(u);
      } else if (a.is_number_integer()) {
        v.kind = RawValue::Kind::kInteger;
        v.integer = a.get<int64_t>();
      } else if (a.is_number_float()) {
        v.kind = RawValue::Kind::kReal;
        v.real = a.get<double>();
      } else {
        Fail(file, number, 0,
             "argument " + std::to_string(i + 1) + " of '" + fact.relation + "' is " +
                 std::string(a.type_name()) + "; expected a string (symbol) or a number");
      }
      fact.values.push_back(std::move(v));
    }
    facts.push_back(std::move(fact));
  });
  return facts;
}

std::vector<RawFact> ParseTsv(const std::string& file, const std::string& relation,
                              std::string_view text) {
  CheckRelationName(relation, file, 0);
  std::vector<RawFact> facts;
  ForEachLine(text, [&](int number, std::string_view line) {
    if (line.empty()) return;
    // Symbols are text: the KB's JSON answers (query, explain, the service)
    // cannot carry bytes that are not UTF-8, as the JSON and Turtle loaders
    // already refuse them.
    if (size_t bad = FirstInvalidUtf8(line); bad != std::string_view::npos) {
      char byte[8];
      std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(line[bad]));
      ThrowInput(file + ":" + std::to_string(number) + ":" + std::to_string(bad + 1) +
                 ": not UTF-8 (byte " + byte + "); facts files are UTF-8 text");
    }
    RawFact fact;
    fact.relation = relation;
    fact.line = number;
    size_t start = 0;
    for (;;) {
      const size_t tab = line.find('\t', start);
      RawValue v;
      v.text = std::string(line.substr(start, tab == std::string_view::npos ? tab : tab - start));
      v.column = static_cast<int>(start + 1);
      fact.values.push_back(std::move(v));
      if (tab == std::string_view::npos) break;
      start = tab + 1;
    }
    facts.push_back(std::move(fact));
  });
  return facts;
}

// Runs `load` on `db`; on any error rolls the database back and rethrows.
template <typename Fn>
LoadReport AllOrNothing(Database& db, Fn&& load) {
  const Database::Checkpoint checkpoint = db.MakeCheckpoint();
  try {
    return load();
  } catch (...) {
    db.Rollback(checkpoint);
    throw;
  }
}

void Merge(LoadReport& into, const LoadReport& from) {
  for (const std::string& f : from.files) into.files.push_back(f);
  for (const auto& e : from.relations) {
    auto it = std::find_if(into.relations.begin(), into.relations.end(),
                           [&](const LoadReport::Entry& x) { return x.relation == e.relation; });
    if (it == into.relations.end()) {
      into.relations.push_back(e);
    } else {
      it->new_tuples += e.new_tuples;
      it->duplicates += e.duplicates;
    }
  }
}

bool HasExtension(const fs::path& p, std::initializer_list<const char*> extensions) {
  const std::string ext = p.extension().string();
  return std::any_of(extensions.begin(), extensions.end(), [&](const char* e) { return ext == e; });
}

LoadReport LoadFile(Database& db, const fs::path& path) {
  const std::string file = path.string();
  if (HasExtension(path, {".facts"})) {
    return LoadTsvFacts(db, file, path.stem().string(), ReadFile(file));
  }
  if (HasExtension(path, {".jsonl", ".ndjson", ".json"})) {
    return LoadJsonLines(db, file, ReadFile(file));
  }
  ThrowInput(file +
             ": unknown input format; expected JSON Lines facts (.jsonl, .ndjson, .json), "
             "tab-separated <relation>.facts, or a directory of .facts files");
}

}  // namespace

size_t LoadReport::new_tuples() const {
  size_t n = 0;
  for (const auto& e : relations) n += e.new_tuples;
  return n;
}

size_t LoadReport::duplicates() const {
  size_t n = 0;
  for (const auto& e : relations) n += e.duplicates;
  return n;
}

LoadReport LoadJsonLines(Database& db, const std::string& file, std::string_view text) {
  return AllOrNothing(db, [&] { return InsertFacts(db, file, ParseJsonLines(file, text)); });
}

LoadReport LoadTsvFacts(Database& db, const std::string& file, const std::string& relation,
                        std::string_view text) {
  return AllOrNothing(db, [&] { return InsertFacts(db, file, ParseTsv(file, relation, text)); });
}

LoadReport LoadFactFiles(Database& db, const std::vector<std::string>& inputs) {
  return AllOrNothing(db, [&] {
    LoadReport report;
    for (const std::string& input : inputs) {
      std::error_code ec;
      const fs::path path(input);
      if (fs::is_directory(path, ec)) {
        std::vector<fs::path> files;
        for (const auto& entry : fs::directory_iterator(path, ec)) {
          if (entry.is_regular_file(ec) && HasExtension(entry.path(), {".facts"})) {
            files.push_back(entry.path());
          }
        }
        if (ec) ThrowInput(input + ": cannot list the directory: " + ec.message());
        if (files.empty()) ThrowInput(input + ": the directory holds no .facts files");
        std::sort(files.begin(), files.end());
        for (const fs::path& f : files) Merge(report, LoadFile(db, f));
      } else if (!fs::exists(path, ec)) {
        ThrowInput(input + ": no such file or directory");
      } else {
        Merge(report, LoadFile(db, path));
      }
    }
    return report;
  });
}

}  // namespace semloc::kb

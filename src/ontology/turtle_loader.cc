#include "ontology/turtle_loader.h"

#include <serd/serd.h>

#include <cctype>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string_view>
#include <vector>

#include "common/diagnostic.h"
#include "common/error.h"
#include "common/json_document.h"
#include "common/text.h"

namespace semloc::ontology {

namespace {

using kb::ColumnType;

// Namespaces that always compact to the same prefix, whatever the file says,
// so that rules can name rdfs:subClassOf and owl:inverseOf reliably.
const std::vector<std::pair<std::string, std::string>>& WellKnown() {
  static const std::vector<std::pair<std::string, std::string>> k = {
      {"rdf", "http://www.w3.org/1999/02/22-rdf-syntax-ns#"},
      {"rdfs", "http://www.w3.org/2000/01/rdf-schema#"},
      {"owl", "http://www.w3.org/2002/07/owl#"},
      {"xsd", "http://www.w3.org/2001/XMLSchema#"},
  };
  return k;
}

bool IsNumericDatatype(std::string_view dt) {
  static const char* kTypes[] = {"xsd:integer",
                                 "xsd:decimal",
                                 "xsd:double",
                                 "xsd:float",
                                 "xsd:int",
                                 "xsd:long",
                                 "xsd:short",
                                 "xsd:byte",
                                 "xsd:nonNegativeInteger",
                                 "xsd:positiveInteger",
                                 "xsd:nonPositiveInteger",
                                 "xsd:negativeInteger",
                                 "xsd:unsignedInt",
                                 "xsd:unsignedLong",
                                 "xsd:unsignedShort",
                                 "xsd:unsignedByte"};
  for (const char* t : kTypes)
    if (dt == t) return true;
  return false;
}

std::string_view View(const SerdNode* n) {
  return n && n->buf ? std::string_view(reinterpret_cast<const char*>(n->buf), n->n_bytes)
                     : std::string_view();
}

struct Statement {
  std::string s, p, o;
  bool literal = false;
  std::string datatype, lang;
};

// State shared with serd's C callbacks.
class Collector {
 public:
  explicit Collector(std::string blank_prefix) : blank_prefix_(std::move(blank_prefix)) {
    env_ = serd_env_new(nullptr);
  }
  ~Collector() { serd_env_free(env_); }
  Collector(const Collector&) = delete;
  Collector& operator=(const Collector&) = delete;

  SerdStatus OnBase(const SerdNode* uri) { return serd_env_set_base_uri(env_, uri); }

  SerdStatus OnPrefix(const SerdNode* name, const SerdNode* uri) {
    SerdStatus st = serd_env_set_prefix(env_, name, uri);
    if (st) return st;
    // Record the namespace as resolved (it may be relative to the base).
    std::string ns = Expand(uri);
    std::string pfx(View(name));
    prefixes_.emplace_back(pfx, ns);
    bool reserved = false;
    for (const auto& [known, known_ns] : WellKnown()) reserved = reserved || known == pfx;
    if (!reserved) names_[ns] = pfx;
    return SERD_SUCCESS;
  }

  SerdStatus OnStatement(const SerdNode* subject, const SerdNode* predicate, const SerdNode* object,
                         const SerdNode* datatype, const SerdNode* lang) {
    Statement st;
    st.s = Term(subject);
    st.p = Term(predicate);
    if (object->type == SERD_LITERAL) {
      st.o = std::string(View(object));
      st.literal = true;
      st.lang = std::string(View(lang));
      if (datatype && datatype->type != SERD_NOTHING)
        st.datatype = Term(datatype);
      else
        st.datatype = st.lang.empty() ? "xsd:string" : "rdf:langString";
    } else {
      st.o = Term(object);
    }
    statements_.push_back(std::move(st));
    return SERD_SUCCESS;
  }

  SerdStatus OnError(const SerdError* e) {
    if (!error_.empty()) return SERD_SUCCESS;  // keep the first one
    char buffer[512];
    va_list args;
    va_copy(args, *e->args);
    std::vsnprintf(buffer, sizeof buffer, e->fmt, args);
    va_end(args);
    error_ = buffer;
    while (!error_.empty() && (error_.back() == '\n' || error_.back() == ' ')) error_.pop_back();
    if (error_.empty()) error_ = reinterpret_cast<const char*>(serd_strerror(e->status));
    line_ = static_cast<int>(e->line);
    column_ = static_cast<int>(e->col);
    return SERD_SUCCESS;
  }

  const std::vector<Statement>& statements() const { return statements_; }
  const std::vector<std::pair<std::string, std::string>>& prefixes() const { return prefixes_; }
  const std::string& error() const { return error_; }
  const std::string& undefined_prefix() const { return undefined_prefix_; }
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  std::string Expand(const SerdNode* n) {
    SerdNode full = serd_env_expand_node(env_, n);
    if (!full.buf) {
      // serd 0.30 leaves CURIE expansion to the sink: an undeclared prefix
      // shows up here.
      std::string_view text = View(n);
      if (n->type == SERD_CURIE && undefined_prefix_.empty())
        undefined_prefix_ = std::string(text.substr(0, text.find(':')));
      return std::string(text);
    }
    std::string out(View(&full));
    serd_node_free(&full);
    return out;
  }

  // IRI -> "pfx:local" (longest namespace wins) or "<iri>".
  std::string Compact(const std::string& iri) const {
    const std::string* best_name = nullptr;
    size_t best_len = 0;
    for (const auto& [name, ns] : WellKnown())
      if (ns.size() > best_len && iri.starts_with(ns)) best_name = &name, best_len = ns.size();
    for (const auto& [ns, name] : names_)
      if (ns.size() > best_len && iri.starts_with(ns)) best_name = &name, best_len = ns.size();
    if (best_name && best_len < iri.size()) return *best_name + ":" + iri.substr(best_len);
    return "<" + iri + ">";
  }

  std::string Term(const SerdNode* n) {
    switch (n->type) {
      case SERD_BLANK:
        return "_:" + blank_prefix_ + std::string(View(n));
      case SERD_URI:
      case SERD_CURIE:
        return Compact(Expand(n));
      default:
        return std::string(View(n));
    }
  }

  SerdEnv* env_;
  std::string blank_prefix_;
  std::map<std::string, std::string> names_;  // namespace -> file's prefix name
  std::vector<std::pair<std::string, std::string>> prefixes_;
  std::vector<Statement> statements_;
  std::string error_;
  std::string undefined_prefix_;
  int line_ = 0, column_ = 0;
};

// Where `pfx:` is first used as a token (serd does not report positions to
// the statement sink): line and column, or 0:0 if not found.
std::pair<int, int> FirstUse(const std::string& text, const std::string& pfx) {
  std::string needle = pfx + ":";
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) {
    char before = at == 0 ? ' ' : text[at - 1];
    if (!(std::isspace(static_cast<unsigned char>(before)) || before == '(' || before == '[' ||
          before == ',' || before == ';'))
      continue;
    int line = 1, col = 1;
    for (size_t i = 0; i < at; ++i) {
      if (text[i] == '\n')
        ++line, col = 1;
      else
        ++col;
    }
    return {line, col};
  }
  return {0, 0};
}

[[noreturn]] void ThrowSyntax(const std::string& text, SourceLocation where, std::string message) {
  Diagnostic d;
  d.location = std::move(where);
  d.message = std::move(message);
  d.help = "fix the Turtle syntax (https://www.w3.org/TR/turtle/); nothing was loaded";
  std::string rendered = d.Render(text);
  if (!rendered.empty() && rendered.back() == '\n') rendered.pop_back();
  ThrowInput(rendered);
}

SerdStatus BaseSink(void* h, const SerdNode* uri) {
  return static_cast<Collector*>(h)->OnBase(uri);
}
SerdStatus PrefixSink(void* h, const SerdNode* name, const SerdNode* uri) {
  return static_cast<Collector*>(h)->OnPrefix(name, uri);
}
SerdStatus StatementSink(void* h, SerdStatementFlags, const SerdNode*, const SerdNode* s,
                         const SerdNode* p, const SerdNode* o, const SerdNode* dt,
                         const SerdNode* lang) {
  return static_cast<Collector*>(h)->OnStatement(s, p, o, dt, lang);
}
SerdStatus ErrorSink(void* h, const SerdError* e) { return static_cast<Collector*>(h)->OnError(e); }

struct ReaderDeleter {
  void operator()(SerdReader* r) const { serd_reader_free(r); }
};

std::string BlankPrefix(const std::string& name) {
  std::string stem = std::filesystem::path(name).stem().string();
  std::string out;
  for (char c : stem) out += (std::isalnum(static_cast<unsigned char>(c)) ? c : '_');
  return (out.empty() ? "b" : out) + "_";
}

// The byte offset of the first '(' or '[' that opens more than `limit`
// nested collections or blank nodes, outside strings, IRIs and comments; npos
// if none. serd parses them recursively: 30,000 levels overflowed the stack.
size_t FirstTooDeepNesting(const std::string& text, int limit) {
  int depth = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '#') {
      while (i < text.size() && text[i] != '\n' && text[i] != '\r') ++i;
    } else if (c == '<') {
      while (i + 1 < text.size() && text[i + 1] != '>') ++i;
      ++i;
    } else if (c == '"' || c == '\'') {
      const bool long_string = text.compare(i, 3, std::string(3, c)) == 0;
      i += long_string ? 3 : 1;
      while (i < text.size()) {
        if (text[i] == '\\') {
          i += 2;
        } else if (text[i] == c && (!long_string || text.compare(i, 3, std::string(3, c)) == 0)) {
          i += long_string ? 2 : 0;
          break;
        } else {
          ++i;
        }
      }
    } else if (c == '\\') {
      ++i;  // an escaped character of a local name: ex:a\(b
    } else if (c == '(' || c == '[') {
      if (++depth > limit) return i;
    } else if ((c == ')' || c == ']') && depth > 0) {
      --depth;
    }
  }
  return std::string::npos;
}

}  // namespace

void DeclareTurtleRelations(kb::Database& db) {
  constexpr ColumnType S = ColumnType::kSymbol, F = ColumnType::kFloat;
  db.Declare("triple", {S, S, S}, {"s", "p", "o"});
  db.Declare("literal", {S, S, S, S, S}, {"s", "p", "lexical", "datatype", "lang"});
  db.Declare("triple_float", {S, S, F}, {"s", "p", "v"});
  db.Declare("prefix", {S, S}, {"name", "namespace"});
}

TurtleStats ParseTurtle(const std::string& text, const std::string& name, kb::Database& db) {
  if (size_t at = FirstTooDeepNesting(text, kMaxTurtleNesting); at != std::string::npos)
    ThrowSyntax(text, LocationOfByte(text, name, at + 1),
                "collections and blank nodes nested more than " +
                    std::to_string(kMaxTurtleNesting) + " deep");
  Collector collector(BlankPrefix(name));
  std::unique_ptr<SerdReader, ReaderDeleter> reader(serd_reader_new(
      SERD_TURTLE, &collector, nullptr, BaseSink, PrefixSink, StatementSink, nullptr));
  if (!reader) ThrowRuntime(name + ": cannot create the Turtle reader");
  serd_reader_set_strict(reader.get(), true);
  serd_reader_set_error_sink(reader.get(), ErrorSink, &collector);
  // serd 0.30 reads past the end of an empty string (valgrind: uninitialised
  // reads, a different error on every run); an empty document holds nothing.
  SerdStatus status =
      text.empty()
          ? SERD_SUCCESS
          : serd_reader_read_string(reader.get(), reinterpret_cast<const uint8_t*>(text.c_str()));
  if (status > SERD_FAILURE || !collector.error().empty())
    ThrowSyntax(text, {name, collector.line(), collector.column()},
                collector.error().empty() ? reinterpret_cast<const char*>(serd_strerror(status))
                                          : collector.error());
  if (!collector.undefined_prefix().empty()) {
    auto [line, col] = FirstUse(text, collector.undefined_prefix());
    ThrowSyntax(text, {name, line, col},
                "undefined prefix '" + collector.undefined_prefix() +
                    ":'; declare it with @prefix before its first use");
  }

  DeclareTurtleRelations(db);
  kb::Relation& triple = *db.Find("triple");
  kb::Relation& literal = *db.Find("literal");
  kb::Relation& triple_float = *db.Find("triple_float");
  kb::Relation& prefix = *db.Find("prefix");
  auto sym = [&](const std::string& s) { return kb::FromSymbol(db.symbols().Intern(s)); };
  TurtleStats stats;
  for (const auto& [pfx, ns] : collector.prefixes()) {
    kb::Word row[] = {sym(pfx), sym(ns)};
    prefix.Insert(row);
    ++stats.prefixes;
  }
  for (const Statement& st : collector.statements()) {
    kb::Word t[] = {sym(st.s), sym(st.p), sym(st.o)};
    triple.Insert(t);
    ++stats.statements;
    if (!st.literal) continue;
    ++stats.literals;
    kb::Word l[] = {t[0], t[1], t[2], sym(st.datatype), sym(st.lang)};
    literal.Insert(l);
    if (IsNumericDatatype(st.datatype)) {
      char* end = nullptr;
      double v = std::strtod(st.o.c_str(), &end);
      if (end && *end == '\0' && end != st.o.c_str()) {
        kb::Word f[] = {t[0], t[1], kb::FromFloat(v)};
        triple_float.Insert(f);
      }
    }
  }
  return stats;
}

TurtleStats LoadTurtle(const std::string& path, kb::Database& db) {
  return ParseTurtle(ReadFile(path), path, db);
}

}  // namespace semloc::ontology

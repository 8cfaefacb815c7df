// LoadTurtle: reads an RDF Turtle file (the ontology, ontology/semloc.ttl, or
// any other) with serd into the fact store as relations the rule programs
// (rules/ontology.dl) reason over:
//
//   triple(s: symbol, p: symbol, o: symbol)          every statement
//   literal(s: symbol, p: symbol, lexical: symbol, datatype: symbol, lang: symbol)
//                                                    statements whose object is a literal
//   triple_float(s: symbol, p: symbol, v: float)     ... whose literal is numeric
//   prefix(name: symbol, namespace: symbol)          the file's @prefix lines
//
// Symbols: an IRI becomes a prefixed name "pfx:local" when a namespace
// covers it — rdf:, rdfs:, owl: and xsd: always under those names, any other
// under the name the file declared for it — else the full IRI in angle
// brackets, "<http://example.org/x>". A blank node becomes "_:<stem>_<id>"
// (stem = the file name without extension, so that two files' blank nodes do
// not merge). A literal's symbol in triple() is its lexical form ("1.5",
// "true", "doorplate_a"); literal() keeps its datatype as a prefixed name
// ("xsd:decimal"; "xsd:string" for plain strings, "rdf:langString" with a
// language tag) and language tag ("" when none). Numeric literals are the
// xsd numeric types: integer, decimal, double, float and integer subtypes.
//
// Errors: a file that cannot be read, or any Turtle syntax error, throws
// Error(kInput) with "file:line:col: error: <serd's message>" and a caret
// line; nothing is inserted then (the file is parsed fully before the first
// insert).
#pragma once

#include <cstddef>
#include <string>

#include "kb/database.h"

namespace semloc::ontology {

// Collections ( ... ) and blank nodes [ ... ] nested deeper than this are a
// syntax error (serd's recursive descent would overflow the stack; an
// ontology nests a few levels).
inline constexpr int kMaxTurtleNesting = 256;

struct TurtleStats {
  size_t statements = 0;  // statements read (duplicates included)
  size_t literals = 0;
  size_t prefixes = 0;
};

TurtleStats LoadTurtle(const std::string& path, kb::Database& db);
// The same for text in memory; `name` stands for the file in messages and
// in blank node names.
TurtleStats ParseTurtle(const std::string& text, const std::string& name, kb::Database& db);

// Declares the four relations above (idempotent); done by Load/ParseTurtle.
void DeclareTurtleRelations(kb::Database& db);

}  // namespace semloc::ontology

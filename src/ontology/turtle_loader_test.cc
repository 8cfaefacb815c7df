#include "ontology/turtle_loader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/error.h"
#include "common/text.h"

namespace semloc::ontology {
namespace {

// Rows of `name` rendered as "a|b|c".
std::vector<std::string> Rows(const kb::Database& db, const std::string& name) {
  std::vector<std::string> out;
  for (const std::vector<std::string>& cells : db.FormattedRows(name))
    out.push_back(JoinStrings(cells, "|"));
  return out;
}

bool Has(const std::vector<std::string>& rows, const std::string& row) {
  return std::find(rows.begin(), rows.end(), row) != rows.end();
}

TEST(TurtleLoaderTest, PrefixesIrisAndLiterals) {
  kb::Database db;
  std::string text = R"(@prefix ex: <http://example.org/ns#> .
@prefix s: <http://www.w3.org/2000/01/rdf-schema#> .
@base <http://example.org/base/> .
ex:A s:subClassOf ex:B ;
     s:label "A thing"@en ;
     ex:width 0.30 ;
     ex:count 3 ;
     ex:big 1e3 ;
     ex:flag true ;
     ex:name "plain" ;
     ex:when "2024-01-01"^^<http://www.w3.org/2001/XMLSchema#date> .
<rel> a <http://other.org/Thing> .
ex:A ex:part [ ex:width 2 ] .
)";
  TurtleStats stats = ParseTurtle(text, "test.ttl", db);
  EXPECT_EQ(stats.prefixes, 2u);
  EXPECT_EQ(stats.statements, 11u);
  auto triples = Rows(db, "triple");
  // rdfs: is always rdfs:, whatever the file calls it.
  EXPECT_TRUE(Has(triples, "ex:A|rdfs:subClassOf|ex:B"));
  EXPECT_TRUE(Has(triples, "ex:A|rdfs:label|A thing"));
  EXPECT_TRUE(Has(triples, "ex:A|ex:width|0.30"));
  EXPECT_TRUE(Has(triples, "ex:A|ex:flag|true"));
  // Relative IRIs resolve against @base; IRIs outside every namespace stay whole.
  EXPECT_TRUE(Has(triples, "<http://example.org/base/rel>|rdf:type|<http://other.org/Thing>"))
      << ::testing::PrintToString(triples);
  // Blank nodes carry the file's stem.
  EXPECT_TRUE(Has(triples, "_:test_b1|ex:width|2") || Has(triples, "_:test_b0|ex:width|2"))
      << ::testing::PrintToString(triples);

  auto literals = Rows(db, "literal");
  EXPECT_TRUE(Has(literals, "ex:A|rdfs:label|A thing|rdf:langString|en"));
  EXPECT_TRUE(Has(literals, "ex:A|ex:width|0.30|xsd:decimal|"));
  EXPECT_TRUE(Has(literals, "ex:A|ex:count|3|xsd:integer|"));
  EXPECT_TRUE(Has(literals, "ex:A|ex:big|1e3|xsd:double|"));
  EXPECT_TRUE(Has(literals, "ex:A|ex:flag|true|xsd:boolean|"));
  EXPECT_TRUE(Has(literals, "ex:A|ex:name|plain|xsd:string|"));
  EXPECT_TRUE(Has(literals, "ex:A|ex:when|2024-01-01|xsd:date|"));

  auto floats = Rows(db, "triple_float");
  EXPECT_TRUE(Has(floats, "ex:A|ex:width|0.3"));
  EXPECT_TRUE(Has(floats, "ex:A|ex:count|3"));
  EXPECT_TRUE(Has(floats, "ex:A|ex:big|1000"));
  EXPECT_EQ(floats.size(), 4u);  // width, count, big, and the blank node's width

  auto prefixes = Rows(db, "prefix");
  EXPECT_TRUE(Has(prefixes, "ex|http://example.org/ns#"));
  EXPECT_EQ(db.Find("triple_float")->types()[2], kb::ColumnType::kFloat);
}

TEST(TurtleLoaderTest, SyntaxErrorHasLineAndColumnAndLoadsNothing) {
  kb::Database db;
  std::string text =
      "@prefix ex: <http://example.org/ns#> .\nex:a ex:b ex:c .\nex:d ex:e \"open .\n";
  try {
    ParseTurtle(text, "bad.ttl", db);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.ttl:3:", 0), 0u) << what;
    EXPECT_NE(what.find("error: "), std::string::npos) << what;
    EXPECT_NE(what.find(" 3 | ex:d ex:e \"open ."), std::string::npos) << what;
  }
  EXPECT_EQ(db.Find("triple"), nullptr);  // nothing declared, nothing inserted
}

TEST(TurtleLoaderTest, UndefinedPrefixIsAnError) {
  kb::Database db;
  try {
    ParseTurtle("ex:a ex:b ex:c .\n", "undef.ttl", db);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("undef.ttl:1:1: error: undefined prefix 'ex:'", 0), 0u)
        << e.what();
  }
}

// Collections and blank nodes nested beyond kMaxTurtleNesting are a syntax
// error at the bracket too many (30,000 levels crashed serd's recursive
// parser); brackets inside strings, IRIs and comments do not count, and the
// limit itself loads.
TEST(TurtleLoaderTest, NestingBeyondTheLimitIsASyntaxError) {
  const std::string head = "@prefix ex: <http://example.org/ns#> .\n";
  // "( ( ... ex:x ) )" and "[ ex:p [ ex:p ... ex:x ] ]", `depth` levels.
  auto nested = [](const std::string& open, char close, int depth) {
    std::string s;
    for (int i = 0; i < depth; ++i) s += open;
    s += "ex:x";
    for (int i = 0; i < depth; ++i) s += std::string(" ") + close;
    return s;
  };
  for (const auto& [open, close] :
       {std::pair{std::string("( "), ')'}, std::pair{std::string("[ ex:p "), ']'}}) {
    kb::Database db;
    try {
      ParseTurtle(head + "ex:a ex:b " + nested(open, close, 30000) + " .\n", "deep.ttl", db);
      FAIL() << "no error";
    } catch (const Error& e) {
      std::string what = e.what();
      // "ex:a ex:b " is 10 columns; the 257th bracket follows 256 levels.
      size_t column = 10 + kMaxTurtleNesting * open.size() + 1;
      EXPECT_EQ(what.rfind("deep.ttl:2:" + std::to_string(column) +
                               ": error: collections and blank nodes nested more than 256 deep",
                           0),
                0u)
          << what.substr(0, 120);
    }
    EXPECT_EQ(db.Find("triple"), nullptr);
  }
  kb::Database db;
  std::string brackets_in_text = "ex:c ex:d \"((((\" , '''[[[''' , <http://e/(((> . # ((((\n";
  ParseTurtle(
      head + "ex:a ex:b " + nested("( ", ')', kMaxTurtleNesting) + " .\n" + brackets_in_text,
      "limit.ttl", db);
  EXPECT_FALSE(Rows(db, "triple").empty());
}

// An empty document is a valid one of no statements (serd 0.30 read past the
// end of an empty string: a different error on every run under valgrind).
TEST(TurtleLoaderTest, AnEmptyDocumentHoldsNothing) {
  kb::Database db;
  ParseTurtle("", "empty.ttl", db);
  EXPECT_TRUE(Rows(db, "triple").empty());
  EXPECT_TRUE(Rows(db, "prefix").empty());
}

TEST(TurtleLoaderTest, MissingFileIsAnInputError) {
  kb::Database db;
  try {
    LoadTurtle("/nonexistent/x.ttl", db);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
  }
}

TEST(TurtleLoaderTest, LoadsTheShippedOntology) {
  kb::Database db;
  TurtleStats stats = LoadTurtle(std::string(SEMLOC_SOURCE_DIR) + "/ontology/semloc.ttl", db);
  EXPECT_GT(stats.statements, 300u);
  auto triples = Rows(db, "triple");
  EXPECT_TRUE(Has(triples, "semloc:DoorplateTypeA|rdfs:subClassOf|semloc:Doorplate"));
  EXPECT_TRUE(Has(triples, "semloc:DoorplateTypeA|semloc:label|doorplate_a"));
  EXPECT_TRUE(Has(triples, "semloc:Tube12|rdfs:subClassOf|semloc:BarcodeTube"));
  EXPECT_TRUE(Has(triples, "semloc:adjacentTo|rdf:type|owl:SymmetricProperty"));
  EXPECT_TRUE(Has(triples, "semloc:sees|owl:inverseOf|semloc:seenFrom"));
  EXPECT_TRUE(Has(triples, "<https://semloc.dev/ontology>|rdf:type|owl:Ontology"));
  auto floats = Rows(db, "triple_float");
  EXPECT_TRUE(Has(floats, "semloc:Doorplate|semloc:mountingHeightMin|1.2"));
  EXPECT_TRUE(Has(floats, "semloc:nearby|semloc:upperBound|1.5"));
  // Loading twice adds nothing (set semantics, same blank node names).
  size_t n = db.Find("triple")->size();
  LoadTurtle(std::string(SEMLOC_SOURCE_DIR) + "/ontology/semloc.ttl", db);
  EXPECT_EQ(db.Find("triple")->size(), n);
}

}  // namespace
}  // namespace semloc::ontology

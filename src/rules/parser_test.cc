#include "rules/parser.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

namespace semloc::rules {
namespace {

Program Parse(const std::string& text, DiagnosticList& d) {
  return ParseProgramText(text, "t.dl", d);
}

Program ParseOk(const std::string& text) {
  DiagnosticList d;
  Program p = Parse(text, d);
  EXPECT_FALSE(d.HasErrors()) << d.Render(p.sources);
  return p;
}

// The expression of the single fact `r(<expr>).`
std::string ExprOf(const std::string& expr) {
  Program p = ParseOk("r(" + expr + ").");
  EXPECT_EQ(p.clauses.size(), 1u);
  if (p.clauses.empty()) return "";
  return ToString(*p.clauses[0].head.args[0]);
}

TEST(ParserTest, DeclarationsDirectivesAndTypes) {
  Program p = ParseOk(
      ".type Id <: symbol\n.decl edge(a: Id, b: number) btree\n.input edge\n"
      ".output edge(IO=file, delimiter=\",\")\n.printsize edge\n"
      ".functor dist(a: float, b: float): float\n");
  ASSERT_EQ(p.types.size(), 1u);
  EXPECT_EQ(p.types[0].base, "symbol");
  ASSERT_EQ(p.declarations.size(), 1u);
  EXPECT_EQ(p.declarations[0].attributes[0].type_name, "Id");
  ASSERT_EQ(p.directives.size(), 3u);
  EXPECT_EQ(p.directives[1].parameters.at("delimiter"), ",");
  ASSERT_EQ(p.functors.size(), 1u);
  EXPECT_EQ(p.functors[0].parameter_types, (std::vector<std::string>{"float", "float"}));
}

TEST(ParserTest, AUnionTypeListsItsMembersWhereTheyAre) {
  Program p = ParseOk(".type U = A | B |\n  C\n.type Same = A\n");
  ASSERT_EQ(p.types.size(), 2u);
  EXPECT_FALSE(p.types[0].alias);
  EXPECT_EQ(p.types[0].base, "A");
  EXPECT_EQ(p.types[0].union_members, (std::vector<std::string>{"A", "B", "C"}));
  ASSERT_EQ(p.types[0].union_member_locations.size(), 3u);
  EXPECT_EQ(p.types[0].union_member_locations[1].column, 15);
  EXPECT_EQ(p.types[0].union_member_locations[2].line, 2);
  EXPECT_TRUE(p.types[1].alias);
  EXPECT_TRUE(p.types[1].union_members.empty());
}

TEST(ParserTest, AnEqrelDeclarationAddsTheEquivalenceClosureRules) {
  Program p = ParseOk(".decl same(a: symbol, b: symbol) eqrel btree\nsame(\"x\", \"y\").\n");
  ASSERT_EQ(p.declarations.size(), 1u);
  std::vector<std::string> rules;
  for (const Clause& c : p.clauses) {
    rules.push_back(c.text);
    EXPECT_EQ(c.id, static_cast<int>(rules.size()) - 1);
  }
  EXPECT_EQ(rules,
            (std::vector<std::string>{"same(X, X) :- same(X, _).  (same is eqrel)",
                                      "same(X, X) :- same(_, X).  (same is eqrel)",
                                      "same(Y, X) :- same(X, Y).  (same is eqrel)",
                                      "same(X, Z) :- same(X, Y), same(Y, Z).  (same is eqrel)",
                                      "same(\"x\", \"y\")."}));
  EXPECT_EQ(p.clauses[0].location.line, 1);
  EXPECT_EQ(p.clauses[0].location.column, 7);
  for (const char* bad : {".decl e(a: symbol) eqrel", ".decl e(a: symbol, b: number) eqrel"}) {
    DiagnosticList d;
    Parse(bad, d);
    ASSERT_EQ(d.error_count(), 1u) << bad;
    EXPECT_EQ(d.diagnostics()[0].message, "an eqrel relation has two attributes of one type");
  }
}

TEST(ParserTest, APrefixOperatorCannotNameARelation) {
  DiagnosticList named;
  Parse(".decl bnot(x: number)", named);
  ASSERT_EQ(named.error_count(), 1u);
  EXPECT_EQ(named.diagnostics()[0].message,
            "'bnot' is a built-in operator and cannot name a relation");
}

TEST(ParserTest, ArithmeticPrecedenceFollowsSouffle) {
  EXPECT_EQ(ExprOf("1 + 2 * 3"), "(1 + (2 * 3))");
  EXPECT_EQ(ExprOf("1 - 2 - 3"), "((1 - 2) - 3)");
  EXPECT_EQ(ExprOf("2 ^ 3 ^ 2"), "(2 ^ (3 ^ 2))");
  EXPECT_EQ(ExprOf("-x ^ 2"), "-(x ^ 2)");
  EXPECT_EQ(ExprOf("8 / 2 % 3"), "((8 / 2) % 3)");
  EXPECT_EQ(ExprOf("(1 + 2) * 3"), "((1 + 2) * 3)");
  // The word operators, loosest first: lor lxor land bor bxor band shifts.
  EXPECT_EQ(ExprOf("a lor b lxor c land d bor e bxor f band g bshl h + i"),
            "(a lor (b lxor (c land (d bor (e bxor (f band (g bshl (h + i))))))))");
  EXPECT_EQ(ExprOf("a bshl b bshr c bshru d"), "(((a bshl b) bshr c) bshru d)");
  EXPECT_EQ(ExprOf("bnot x ^ 2 * lnot y"), "(bnot (x ^ 2) * lnot y)");
  EXPECT_EQ(ExprOf("-bnot x"), "-bnot x");
}

TEST(ParserTest, NumberLimitsFloatsAndStrings) {
  Program p = ParseOk("r(9223372036854775807). r(-9223372036854775808). r(2.5e-1). r(\"a\\tb\").");
  ASSERT_EQ(p.clauses.size(), 4u);
  EXPECT_EQ(p.clauses[0].head.args[0]->number, std::numeric_limits<int64_t>::max());
  EXPECT_EQ(p.clauses[1].head.args[0]->number, std::numeric_limits<int64_t>::min());
  EXPECT_DOUBLE_EQ(p.clauses[2].head.args[0]->real, 0.25);
  EXPECT_EQ(p.clauses[3].head.args[0]->name, "a\tb");
  // From 2^63 up a literal is an unsigned's, to 2^64 - 1.
  Program u = ParseOk("r(9223372036854775808). r(18446744073709551615).");
  EXPECT_TRUE(u.clauses[0].head.args[0]->unsigned_literal);
  EXPECT_EQ(ToString(*u.clauses[1].head.args[0]), "18446744073709551615");
  // The error is at the digits (after a minus).
  for (auto [text, column] :
       {std::pair{"r(18446744073709551616).", 3}, std::pair{"r(-9223372036854775809).", 4}}) {
    DiagnosticList d;
    Parse(text, d);
    ASSERT_TRUE(d.HasErrors()) << text;
    EXPECT_NE(d.diagnostics()[0].message.find("out of range"), std::string::npos) << text;
    EXPECT_EQ(d.diagnostics()[0].location.column, column) << text;
  }
}

TEST(ParserTest, MultipleHeadsAndDisjunctionBecomeSeparateClauses) {
  Program p = ParseOk("a(x), b(x) :- c(x) ; d(x).\ne(x) :- (c(x) ; d(x)), f(x).");
  ASSERT_EQ(p.clauses.size(), 6u);
  EXPECT_EQ(p.clauses[0].head.relation, "a");
  EXPECT_EQ(p.clauses[0].body[0].atom.relation, "c");
  EXPECT_EQ(p.clauses[1].body[0].atom.relation, "d");
  EXPECT_EQ(p.clauses[2].head.relation, "b");
  EXPECT_EQ(p.clauses[5].body.size(), 2u);
  EXPECT_EQ(p.clauses[5].body[1].atom.relation, "f");
  EXPECT_EQ(p.clauses[0].text, "a(x), b(x) :- c(x) ; d(x).");
}

TEST(ParserTest, NegationComparisonsWildcardsFunctorsAggregates) {
  Program p = ParseOk(
      "r(x, n) :- p(x, _), !q(x), x != \"a\", n = count : { s(x, _) }, "
      "m = sum y : s(x, y), strlen(x) > 2, z = @dist(1.0, 2.0), n >= 0, m <= z.");
  ASSERT_EQ(p.clauses.size(), 1u);
  const auto& body = p.clauses[0].body;
  ASSERT_EQ(body.size(), 9u);
  EXPECT_EQ(body[1].kind, Literal::Kind::kNegatedAtom);
  EXPECT_EQ(body[0].atom.args[1]->kind, Expr::Kind::kWildcard);
  EXPECT_EQ(body[3].rhs->kind, Expr::Kind::kAggregate);
  EXPECT_EQ(body[3].rhs->aggregate_op, AggregateOp::kCount);
  EXPECT_EQ(body[4].rhs->aggregate_op, AggregateOp::kSum);
  EXPECT_EQ(body[5].lhs->kind, Expr::Kind::kFunctor);
  EXPECT_EQ(body[6].rhs->kind, Expr::Kind::kUserFunctor);
}

TEST(ParserTest, MatchAndContainsAreConstraintsWrittenAsCalls) {
  Program p = ParseOk(
      "r(x) :- c(x), match(\"a.*\", x), !match(cat(x, \"b\"), x), contains(\"p\", x), "
      "!contains(x, \"q\").");
  ASSERT_EQ(p.clauses.size(), 1u);
  const auto& body = p.clauses[0].body;
  ASSERT_EQ(body.size(), 5u);
  const char* ops[] = {"match", "!match", "contains", "!contains"};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(body[i + 1].kind, Literal::Kind::kComparison) << i;
    EXPECT_EQ(body[i + 1].op, ops[i]);
  }
  EXPECT_EQ(body[2].lhs->kind, Expr::Kind::kFunctor);
  EXPECT_EQ(body[2].location.column, 32);  // the '!'
  EXPECT_EQ(ToString(body[1]), "match(\"a.*\", x)");
  EXPECT_EQ(ToString(body[4]), "!contains(x, \"q\")");

  // Any other number of arguments is an atom (of a relation of that name,
  // if the analysis finds one declared).
  Program three = ParseOk("r(x) :- c(x), !match(x, \"a\", \"b\").");
  EXPECT_EQ(three.clauses[0].body[1].kind, Literal::Kind::kNegatedAtom);
  EXPECT_EQ(three.clauses[0].body[1].atom.relation, "match");
  EXPECT_EQ(three.clauses[0].body[1].atom.args.size(), 3u);
}

TEST(ParserTest, SouffleFeaturesOutsideTheSubsetAreNamedWhereTheyStart) {
  struct Case {
    const char* text;
    const char* message;
    int column;
  } cases[] = {
      {"r(X, Y1) <= r(X, Y2) :- Y1 < Y2.",
       "subsumptive clauses (head <= head :- body) are not supported", 10},
      {".type T = A {x: number} | B {}",
       "algebraic data types (.type T = A {...} | B {...}) are not supported", 13},
      {".type U <: A | B", "a union type is declared with '=', not '<:'", 14},
      {".type R = [a: number]", "record types are not supported", 11},
      {"r([1, 2]).", "records ([...]) are not supported", 3},
      {"r($Node(1)).", "ADTs ('$') are not supported", 3},
  };
  for (const Case& c : cases) {
    DiagnosticList d;
    Parse(c.text, d);
    ASSERT_EQ(d.error_count(), 1u) << c.text;
    EXPECT_EQ(d.diagnostics()[0].message, c.message) << c.text;
    EXPECT_EQ(d.diagnostics()[0].location.column, c.column) << c.text;
  }
}

TEST(ParserTest, ReportsEverySyntaxErrorWithLocation) {
  DiagnosticList d;
  Program p = Parse("p(x) :- q(x)\nr(x) :- s(x).\nt(x :- u(x).\nv(1).\n", d);
  ASSERT_EQ(d.error_count(), 2u) << d.Render(p.sources);
  EXPECT_EQ(d.diagnostics()[0].location.line, 2);  // missing '.' found at 'r'
  EXPECT_EQ(d.diagnostics()[0].location.column, 1);
  EXPECT_EQ(d.diagnostics()[1].location.line, 3);
  EXPECT_EQ(d.diagnostics()[1].location.column, 5);
  // v(1). after the errors still parsed.
  ASSERT_FALSE(p.clauses.empty());
  EXPECT_EQ(p.clauses.back().head.relation, "v");
  std::string rendered = d.Render(p.sources);
  EXPECT_NE(rendered.find("t.dl:3:5: error"), std::string::npos) << rendered;
  EXPECT_NE(rendered.find(" 3 | t(x :- u(x)."), std::string::npos) << rendered;
}

TEST(ParserTest, RejectsUnsupportedFeaturesClearly) {
  for (const char* text :
       {".decl e(a: number) btree_delete", ".type T = [a: number]", ".limitsize r(n = 5)"}) {
    DiagnosticList d;
    Parse(text, d);
    ASSERT_TRUE(d.HasErrors()) << text;
    EXPECT_NE(d.diagnostics()[0].message.find("not supported"), std::string::npos) << text;
  }
}

// The clauses of `p` deriving `relation`, as source renderings of their bodies.
std::vector<std::string> BodiesOf(const Program& p, const std::string& relation) {
  std::vector<std::string> out;
  for (const Clause& c : p.clauses) {
    if (c.head.relation != relation) continue;
    std::string body;
    for (const Literal& l : c.body) body += (body.empty() ? "" : ", ") + ToString(l);
    out.push_back(body);
  }
  return out;
}

const Declaration* FindDecl(const Program& p, const std::string& name) {
  for (const Declaration& d : p.declarations)
    if (d.name == name) return &d;
  return nullptr;
}

TEST(ParserTest, ComponentInstancesQualifyTheirRelationsAndBindTypeParameters) {
  // The instance comes before the definition: .init's are read at the end.
  Program p = ParseOk(
      ".init g = Graph<number>\n"
      ".comp Graph<N> {\n"
      "  .decl edge(a: N, b: N)\n"
      "  .decl path(a: N, b: N)\n"
      "  path(x, y) :- edge(x, y).\n"
      "  path(x, z) :- path(x, y), edge(y, z).\n"
      "  .output path\n"
      "}\n"
      ".init h = Graph<symbol>\n"
      "g.edge(1, 2).\n"
      ".decl all(a: number)\n"
      "all(x) :- g.path(x, _), !h.path(\"a\", _).\n");
  ASSERT_NE(FindDecl(p, "g.edge"), nullptr);
  ASSERT_NE(FindDecl(p, "h.path"), nullptr);
  EXPECT_EQ(FindDecl(p, "g.edge"), FindDecl(p, "g.edge"));
  EXPECT_EQ(FindDecl(p, "g.edge")->attributes[1].type_name, "number");
  EXPECT_EQ(FindDecl(p, "h.edge")->attributes[0].type_name, "symbol");
  EXPECT_EQ(FindDecl(p, "edge"), nullptr);
  EXPECT_EQ(BodiesOf(p, "g.path"),
            (std::vector<std::string>{"g.edge(x, y)", "g.path(x, y), g.edge(y, z)"}));
  EXPECT_EQ(BodiesOf(p, "all"), (std::vector<std::string>{"g.path(x, _), !h.path(\"a\", _)"}));
  ASSERT_EQ(p.directives.size(), 2u);
  EXPECT_EQ(p.directives[0].relation, "g.path");
  EXPECT_EQ(p.directives[1].relation, "h.path");
  // Explanations show which instance a rule is of.
  for (const Clause& c : p.clauses) {
    if (c.head.relation == "h.path") {
      EXPECT_NE(c.text.find("(in instance h)"), std::string::npos);
    }
  }
}

TEST(ParserTest, ComponentsInheritAndOverrideAndNest) {
  Program p = ParseOk(
      ".comp Base<T> {\n"
      "  .type Key <: T\n"
      "  .decl item(x: Key)\n"
      "  .decl best(x: Key) overridable\n"
      "  best(x) :- item(x).\n"
      "}\n"
      ".comp Derived<U> : Base<U> {\n"
      "  .override best\n"
      "  best(x) :- item(x), x != \"skip\".\n"
      "  .comp Counter { .decl n(x: number) n(c) :- c = count : { item(_) }. }\n"
      "  .init counter = Counter\n"
      "  .decl uses(x: number)\n"
      "  uses(x) :- counter.n(x).\n"
      "}\n"
      ".decl item(x: symbol)\n"
      ".init d = Derived<symbol>\n");
  // Base's rule for best is left out; Derived's is kept.
  EXPECT_EQ(BodiesOf(p, "d.best"), (std::vector<std::string>{"d.item(x), x != \"skip\""}));
  // A type the body declares is the instance's; the parameter is its base.
  std::string key_base;
  for (const TypeDeclaration& t : p.types)
    if (t.name == "d.Key") key_base = t.base;
  EXPECT_EQ(key_base, "symbol");
  EXPECT_EQ(FindDecl(p, "d.item")->attributes[0].type_name, "d.Key");
  // The nested instance reads the enclosing instance's relation, not the
  // program's `item`.
  EXPECT_EQ(BodiesOf(p, "d.counter.n"), (std::vector<std::string>{"c = count : { d.item(_) }"}));
  EXPECT_EQ(BodiesOf(p, "d.uses"), (std::vector<std::string>{"d.counter.n(x)"}));
}

TEST(ParserTest, ATypeParameterCanNameTheComponentToInstantiateOrInherit) {
  Program p = ParseOk(
      ".decl out(x: number)\n"
      ".comp Choose<Which> {\n"
      "  .comp One { out(1). }\n"
      "  .comp Two { out(2). }\n"
      "  .init chosen = Which\n"
      "}\n"
      ".init c = Choose<Two>\n"
      ".comp Store<T> { .decl item(x: T) }\n"
      ".comp Numbers : Store<number> { }\n"
      ".comp Counted<S> : S { .decl n(x: number) n(k) :- k = count : { item(_) }. }\n"
      ".init s = Counted<Numbers>\n");
  EXPECT_EQ(BodiesOf(p, "out"), (std::vector<std::string>{""}));
  ASSERT_EQ(p.clauses.size(), 2u);
  EXPECT_EQ(ToString(p.clauses[0].head), "out(2)");
  ASSERT_NE(FindDecl(p, "s.item"), nullptr);
  EXPECT_EQ(FindDecl(p, "s.item")->attributes[0].type_name, "number");
  EXPECT_EQ(BodiesOf(p, "s.n"), (std::vector<std::string>{"k = count : { s.item(_) }"}));
}

TEST(ParserTest, NestedComponentDefinitionsAreTheirComponentsWhateverTheOrder) {
  // Two components define their own Helper; each instance reads its own,
  // and a body may instantiate one it defines further down.
  Program p = ParseOk(
      ".decl h(x: number)\n"
      ".comp X1 { .init hh = Helper .comp Helper { h(1). } }\n"
      ".comp X2 { .comp Helper { h(2). } .init hh = Helper }\n"
      ".comp X3 : X2 { .init again = Helper }\n"
      ".init a = X1\n.init b = X2\n.init c = X3\n");
  std::vector<std::string> heads;
  for (const Clause& c : p.clauses) heads.push_back(ToString(c.head));
  EXPECT_EQ(heads, (std::vector<std::string>{"h(1)", "h(2)", "h(2)", "h(2)"}));
}

TEST(ParserTest, AGenericComponentNoInstanceReadsIsCheckedForSyntaxOnly) {
  // Its parameter names a component only an instance would bind.
  DiagnosticList d;
  Program p = Parse(".comp Case<Sel> { .init s = Sel .decl w(x: number) w(X) :- s.v(X). }\n", d);
  EXPECT_FALSE(d.HasErrors()) << d.Render(p.sources);
  EXPECT_TRUE(p.declarations.empty());
  DiagnosticList bad;
  Parse(".comp Case<Sel> { .init s = Sel w(X) :- . }\n", bad);
  ASSERT_TRUE(bad.HasErrors());
  EXPECT_EQ(bad.diagnostics()[0].location.column, 41);
}

TEST(ParserTest, LongOrBranchingInheritanceIsAnErrorNotACrash) {
  std::string chain = ".comp C0 { .decl r(x: number) }\n";
  for (int i = 1; i < 2000; ++i)
    chain += ".comp C" + std::to_string(i) + " : C" + std::to_string(i - 1) + " { }\n";
  chain += ".init a = C1999\n";
  DiagnosticList d;
  Parse(chain, d);
  ASSERT_TRUE(d.HasErrors());
  EXPECT_NE(d.diagnostics()[0].message.find("deeper than 64 levels"), std::string::npos);
  std::string diamond = ".comp C0 { }\n";
  for (int i = 1; i < 40; ++i) {
    const std::string base = "C" + std::to_string(i - 1);
    diamond += ".comp C" + std::to_string(i) + " : " + base + ", " + base + " { }\n";
  }
  diamond += ".init a = C39\n";
  DiagnosticList e;
  Parse(diamond, e);
  ASSERT_TRUE(e.HasErrors());
  EXPECT_NE(e.diagnostics()[0].message.find("expands to more than 10000 bodies"),
            std::string::npos);
  EXPECT_EQ(e.diagnostics()[0].location.line, 41);
  std::string nested;
  for (int i = 0; i < 100; ++i) nested += ".comp N" + std::to_string(i) + " {\n";
  nested += std::string(100, '}');
  DiagnosticList f;
  Parse(nested, f);
  ASSERT_TRUE(f.HasErrors());
  EXPECT_NE(f.diagnostics()[0].message.find("nested deeper than 64 levels"), std::string::npos);
}

TEST(ParserTest, ComponentErrorsNameThePlaceAndTheCause) {
  struct Case {
    const char* text;
    const char* message;
    int line, column;
  };
  const Case cases[] = {
      {".init x = Missing", "no component named 'Missing'", 1, 11},
      {".comp A {}\n.init x = A<number>", "takes 0 type argument(s), given 1", 2, 11},
      {".comp C<T> { .init c = C<T> }\n.init x = C<number>", "instantiated inside itself", 1, 24},
      {".comp A : B {}\n.comp B : A {}\n.init x = A", "inheritance cycle", 2, 11},
      {".comp A {}\n.comp A {}", "component 'A' is defined twice", 2, 7},
      {".override r", "belongs in the body of a component", 1, 1},
      {".comp A {}\n.comp B : A { .override r }\n.init x = B", "none of its bases declares", 2, 7},
      {".comp A { .decl r(x: number)", "the body of component 'A' is not closed", 1, 9},
      {".comp A { .include \"x.dl\" }\n.init x = A", "'.include' inside a component body", 1, 11},
      {".decl a.b(x: number)", "without a '.', found 'a.b'", 1, 7},
      {".comp C {.decl r(x: number)}\n.init c = C\n.init c = C", "instance 'c' is made twice", 3,
       11},
      {".comp A {.decl r(x: number)}\n.comp B : A {}\n.comp C : A {}\n.comp D : B, C {}\n"
       ".init d = D",
       "component 'A' is inherited twice", 5, 11},
      {".comp C { .functor f(x: number): number }\n.init c = C", "'.functor' inside a component", 1,
       11},
      {".comp C<T, T> {}", "names type parameter 'T' twice", 1, 8},
      {".comp C { r(1) }", "found '}' (the end of the component body)", 1, 16},
      {".comp X { .comp Helper {} }\n.init a = X\n.init h = Helper", "no component named 'Helper'",
       3, 11},
      {".decl v(x: number)\nv(a.b) :- v(1).", "'a.b' is not a variable name", 2, 3},
  };
  for (const Case& c : cases) {
    DiagnosticList d;
    Program p = Parse(c.text, d);
    ASSERT_TRUE(d.HasErrors()) << c.text;
    const Diagnostic& first = d.diagnostics()[0];
    EXPECT_NE(first.message.find(c.message), std::string::npos) << c.text << "\n" << first.message;
    EXPECT_EQ(first.location.line, c.line) << c.text;
    EXPECT_EQ(first.location.column, c.column) << c.text;
  }
}

TEST(ParserTest, ASyntaxErrorInAComponentIsReportedOnceWhetherOrNotItIsInstantiated) {
  for (const char* inits : {"", ".init a = A\n.init b = A\n"}) {
    DiagnosticList d;
    Parse(std::string(".comp A {\n  .decl r(x: number)\n  r(1) :- .\n}\n") + inits, d);
    ASSERT_EQ(d.diagnostics().size(), 1u) << inits << d.Render({});
    EXPECT_EQ(d.diagnostics()[0].location.line, 3);
    EXPECT_EQ(d.diagnostics()[0].location.column, 11);
  }
}

TEST(ParserTest, InstancesThatMultiplyAreStopped) {
  // 2^40 bodies: refused with an error instead of read.
  std::string text = ".comp C0 { .decl r(x: number) r(1). }\n";
  for (int i = 1; i <= 40; ++i) {
    text += ".comp C" + std::to_string(i) + " { .init a = C" + std::to_string(i - 1) +
            " .init b = C" + std::to_string(i - 1) + " }\n";
  }
  text += ".init top = C40\n";
  DiagnosticList d;
  Parse(text, d);
  ASSERT_TRUE(d.HasErrors());
  EXPECT_NE(d.Render({}).find("expand to more than"), std::string::npos) << d.Render({});
}

TEST(ParserTest, AComponentOfAnIncludedFileCanBeInstantiated) {
  const std::map<std::string, std::string> files = {
      {"lib.dl", ".comp Set<T> { .decl member(x: T) }\n"}};
  DiagnosticList d;
  Program p = ParseProgramText(".include \"lib.dl\"\n.init s = Set<number>\ns.member(3).\n",
                               "main.dl", d, &files);
  ASSERT_FALSE(d.HasErrors()) << d.Render(p.sources);
  ASSERT_NE(FindDecl(p, "s.member"), nullptr);
  EXPECT_EQ(FindDecl(p, "s.member")->location.file, "lib.dl");
  EXPECT_EQ(BodiesOf(p, "s.member").size(), 1u);
}

TEST(ParserTest, QuerySyntaxTreatsLowercaseIdentifiersAsSymbols) {
  DiagnosticList d;
  auto alts = ParseQuery("near(X, robot), class(X, doorplate_a) ; near(X, _)", "<query>", d);
  ASSERT_FALSE(d.HasErrors());
  ASSERT_EQ(alts.size(), 2u);
  EXPECT_EQ(alts[0][0].atom.args[0]->kind, Expr::Kind::kVariable);
  EXPECT_EQ(alts[0][0].atom.args[1]->kind, Expr::Kind::kString);
  EXPECT_EQ(alts[0][0].atom.args[1]->name, "robot");
  DiagnosticList bad;
  ParseQuery("near(X, robot", "<query>", bad);
  ASSERT_TRUE(bad.HasErrors());
  EXPECT_EQ(bad.diagnostics()[0].location.column, 14);
}

TEST(ParserTest, IncludeCycleIsReported) {
  std::string dir = ::testing::TempDir() + "/semloc_include_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir + "/a.dl") << ".include \"b.dl\"\n.decl a(x: number)\n";
    std::ofstream(dir + "/b.dl") << ".include \"a.dl\"\n.decl b(x: number)\n";
  }
  DiagnosticList d;
  Program p = ParseProgramFile(dir + "/a.dl", d);
  ASSERT_EQ(d.error_count(), 1u);
  EXPECT_NE(d.diagnostics()[0].message.find("include cycle"), std::string::npos);
  EXPECT_EQ(p.declarations.size(), 2u);
}

std::string Repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

// The single diagnostic of parsing `text`: "line:col: message", or "" when
// it parses.
std::string OnlyDiagnostic(const std::string& text) {
  DiagnosticList d;
  Parse(text, d);
  if (d.diagnostics().empty()) return "";
  EXPECT_EQ(d.diagnostics().size(), 1u);
  const Diagnostic& first = d.diagnostics()[0];
  return std::to_string(first.location.line) + ":" + std::to_string(first.location.column) + ": " +
         first.message;
}

// kMaxExpressionDepth counts the leaf too: 255 operators, parentheses,
// minus signs or functor calls above a constant are the most there can be.
// Found by tools/fuzz (fuzz_rules_query, a timeout): a '(' is first read as a
// parenthesised body and, when that fails, as an expression, whose aggregates
// hold bodies again; retrying at every level doubled the work per level (20
// levels of this took 38 s, 40 would take days and time this test out). A
// '(' that is no body is now tried once.
TEST(ParserTest, NestedAggregatesInParenthesesParseInLinearTime) {
  std::string query = "near(X, robot)";
  for (int level = 0; level < 40; ++level) query = "(count : { " + query + " }) >= 0";
  DiagnosticList d;
  auto alts = ParseQuery(query, "<query>", d);
  ASSERT_FALSE(d.HasErrors());
  ASSERT_EQ(alts.size(), 1u);
  ASSERT_EQ(alts[0].size(), 1u);
  EXPECT_EQ(alts[0][0].kind, Literal::Kind::kComparison);
  EXPECT_EQ(alts[0][0].op, ">=");
}

TEST(ParserTest, ExpressionsNestedDeeperThanTheLimitAreAnErrorAtTheTokenTooMany) {
  ASSERT_EQ(kMaxExpressionDepth, 256);
  const std::string too_deep = ": expression nested too deeply (more than 256 levels)";
  // A left-associative chain: the 256th '+' is at column 4 * 256 + 1.
  EXPECT_EQ(OnlyDiagnostic("r(1" + Repeat(" + 1", 255) + ")."), "");
  EXPECT_EQ(OnlyDiagnostic("r(1" + Repeat(" + 1", 256) + ")."), "1:1025" + too_deep);
  EXPECT_EQ(OnlyDiagnostic("r(1" + Repeat(" * 2", 256) + ")."), "1:1025" + too_deep);
  // Far longer chains stop at the same place (the fuzzer's crash).
  EXPECT_EQ(OnlyDiagnostic("r(1" + Repeat(" + 1", 20000) + ")."), "1:1025" + too_deep);
  // Parentheses: the 256th '(' is at column 2 + 256.
  EXPECT_EQ(OnlyDiagnostic("r(" + Repeat("(", 255) + "1" + Repeat(")", 255) + ")."), "");
  EXPECT_EQ(OnlyDiagnostic("r(" + Repeat("(", 256) + "1" + Repeat(")", 256) + ")."),
            "1:258" + too_deep);
  EXPECT_EQ(OnlyDiagnostic("r(" + Repeat("(", 10000) + "1" + Repeat(")", 10000) + ")."),
            "1:258" + too_deep);
  // Unary minus above a variable (above a number the last one folds into it).
  EXPECT_EQ(OnlyDiagnostic("r(" + Repeat("- ", 255) + "X)."), "");
  EXPECT_EQ(OnlyDiagnostic("r(" + Repeat("- ", 256) + "X)."), "1:513" + too_deep);
  EXPECT_EQ(OnlyDiagnostic("r(" + Repeat("-", 100000) + "X)."), "1:258" + too_deep);
  // Functor arguments and the right-associative '^'.
  EXPECT_EQ(OnlyDiagnostic("r(" + Repeat("abs(", 255) + "1" + Repeat(")", 255) + ")."), "");
  EXPECT_EQ(OnlyDiagnostic("r(" + Repeat("abs(", 256) + "1" + Repeat(")", 256) + ")."),
            "1:1023" + too_deep);
  EXPECT_EQ(OnlyDiagnostic("r(2" + Repeat("^2", 255) + ")."), "");
  EXPECT_EQ(OnlyDiagnostic("r(2" + Repeat("^2", 256) + ")."), "1:514" + too_deep);
  // Levels add up across kinds: 100 parentheses around a chain of 155
  // operators make 256 levels with the leaf, one more operator is too many.
  EXPECT_EQ(
      OnlyDiagnostic("r(" + Repeat("(", 100) + "1" + Repeat(" + 1", 155) + Repeat(")", 100) + ")."),
      "");
  EXPECT_EQ(
      OnlyDiagnostic("r(" + Repeat("(", 100) + "1" + Repeat(" + 1", 156) + Repeat(")", 100) + ")."),
      "1:" + std::to_string(102 + 1 + 4 * 155 + 2) + too_deep);
  // A parenthesised body nests alike.
  EXPECT_EQ(OnlyDiagnostic("p(X) :- " + Repeat("(", 256) + "q(X)" + Repeat(")", 256) + "."),
            "1:264" + too_deep);
}

// A huge token in an edited file is quoted in part, with its size.
TEST(ParserTest, AHugeUnexpectedTokenIsQuotedInPart) {
  const std::string message = OnlyDiagnostic("r(1) " + std::string(100000, 'z') + ".");
  EXPECT_NE(message.find("'" + std::string(60, 'z') + "... (100000 bytes)'"), std::string::npos)
      << message.substr(0, 200);
  EXPECT_LT(message.size(), 400u);
}

TEST(ParserTest, RangeCallsBecomeVariablesBoundAtTheEndOfTheirConjunction) {
  Program p = ParseOk(
      "r(range(0, 3) * 2) :- a(X), X = range(1, 4).\n"
      "c(N) :- N = count : { a(range(0, X)), b(X) }.\n");
  ASSERT_EQ(p.clauses.size(), 2u);
  const Clause& r = p.clauses[0];
  EXPECT_EQ(ToString(*r.head.args[0]), "(range#1 * 2)");
  ASSERT_EQ(r.body.size(), 3u);
  // `X = range(...)` is left as it is written; the head's call is bound last.
  EXPECT_EQ(ToString(r.body[1]), "X = range(1, 4)");
  EXPECT_EQ(ToString(r.body[2]), "range#1 = range(0, 3)");
  EXPECT_TRUE(IsRangeVariable("range#1"));
  EXPECT_FALSE(IsRangeVariable("range"));
  // An aggregate's call is bound inside the aggregate's body.
  const Clause& c = p.clauses[1];
  ASSERT_EQ(c.body.size(), 1u);
  EXPECT_EQ(ToString(c.body[0]), "N = count : { a(range#1), b(X), range#1 = range(0, X) }");
  // Queries too.
  DiagnosticList q;
  auto alternatives = ParseQuery("a(range(0, 2))", "<query>", q);
  ASSERT_EQ(alternatives.size(), 1u);
  ASSERT_EQ(alternatives[0].size(), 2u);
  EXPECT_EQ(ToString(alternatives[0][1]), "range#1 = range(0, 2)");
}

TEST(ParserTest, PragmaIsIgnoredWithAWarningAndPlanSilently) {
  DiagnosticList d;
  Program p = Parse(".pragma \"magic-transform\" \"*\"\nr(1).\n.plan 0:(1,2), 1:(2,1)\nr(2).\n", d);
  EXPECT_FALSE(d.HasErrors()) << d.Render(p.sources);
  ASSERT_EQ(d.diagnostics().size(), 1u);
  EXPECT_EQ(d.diagnostics()[0].message, ".pragma \"magic-transform\" \"*\" is ignored");
  EXPECT_EQ(p.clauses.size(), 2u);
}

TEST(ParserTest, TrueAndFalseAreBodyLiterals) {
  Program p = ParseOk("r(1) :- true.\nr(2) :- false, s(2).\n");
  ASSERT_EQ(p.clauses.size(), 2u);
  EXPECT_EQ(ToString(p.clauses[0].body[0]), "0 = 0");
  EXPECT_EQ(ToString(p.clauses[1].body[0]), "0 = 1");
}

TEST(ParserTest, AsIsACastOfOneValueToANamedType) {
  EXPECT_EQ(ExprOf("as(X + 1, Weight)"), "as((X + 1), Weight)");
  // A cast may start a body literal (it is no atom).
  Program p = ParseOk("r(X) :- s(X), as(X, Weight) > 3.");
  ASSERT_EQ(p.clauses[0].body.size(), 2u);
  EXPECT_EQ(p.clauses[0].body[1].kind, Literal::Kind::kComparison);
  DiagnosticList d;
  Parse("r(as(1 number)).\nr(as(1, \"number\")).\n", d);
  ASSERT_EQ(d.error_count(), 2u);
  EXPECT_NE(d.diagnostics()[0].message.find("expected ',' between the value and the type"),
            std::string::npos);
  EXPECT_NE(d.diagnostics()[1].message.find("expected a type name in as(value, type)"),
            std::string::npos);
}

TEST(ParserTest, TooDeepExpressionReportsAndParsingGoesOn) {
  DiagnosticList d;
  Program p = Parse("r(1" + Repeat(" + 1", 300) + ").\nr(2).\n", d);
  ASSERT_EQ(d.error_count(), 1u);
  EXPECT_NE(d.diagnostics()[0].help.find("intermediate variables"), std::string::npos);
  ASSERT_EQ(p.clauses.size(), 1u);
  EXPECT_EQ(ToString(*p.clauses[0].head.args[0]), "2");
  // Queries and goals have the same limit.
  DiagnosticList q;
  ParseQuery("p(X), X = " + Repeat("(", 300) + "1" + Repeat(")", 300), "<query>", q);
  ASSERT_EQ(q.error_count(), 1u);
  EXPECT_EQ(q.diagnostics()[0].location.column, 11 + 255);
  DiagnosticList g;
  ParseGoal("p(" + Repeat("-", 300) + "X)", "<goal>", g);
  ASSERT_EQ(g.error_count(), 1u);
  EXPECT_EQ(g.diagnostics()[0].location.column, 3 + 255);
}

}  // namespace
}  // namespace semloc::rules

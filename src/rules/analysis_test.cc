#include "rules/analysis.h"

#include <gtest/gtest.h>

#include "rules/parser.h"

namespace semloc::rules {
namespace {

struct Checked {
  AnalyzedProgram program;
  DiagnosticList diagnostics;
  std::string rendered;
};

Checked Check(const std::string& text) {
  Checked c;
  Program p = ParseProgramText(text, "t.dl", c.diagnostics);
  std::map<std::string, std::string> sources = p.sources;
  EXPECT_FALSE(c.diagnostics.HasErrors()) << c.diagnostics.Render(sources);
  c.program = Analyze(std::move(p), c.diagnostics);
  c.rendered = c.diagnostics.Render(sources);
  return c;
}

// The single error's message; fails unless there is exactly one error.
const Diagnostic& OnlyError(const Checked& c) {
  static const Diagnostic kNone;
  const Diagnostic* found = nullptr;
  int errors = 0;
  for (const Diagnostic& d : c.diagnostics.diagnostics()) {
    if (d.severity == Diagnostic::Severity::kError) {
      found = &d;
      ++errors;
    }
  }
  EXPECT_EQ(errors, 1) << c.rendered;
  return found ? *found : kNone;
}

TEST(AnalysisTest, WellFormedProgramHasStrataInDependencyOrder) {
  Checked c = Check(
      ".decl e(x: number, y: number)\n.decl p(x: number, y: number)\n.decl q(x: number)\n"
      "p(x, y) :- e(x, y).\np(x, z) :- p(x, y), e(y, z).\nq(x) :- e(x, _), !p(x, x).\n");
  EXPECT_FALSE(c.diagnostics.HasErrors()) << c.rendered;
  int e = c.program.RelationId("e"), p = c.program.RelationId("p"), q = c.program.RelationId("q");
  EXPECT_LT(c.program.relations[e].stratum, c.program.relations[p].stratum);
  EXPECT_LT(c.program.relations[p].stratum, c.program.relations[q].stratum);
  EXPECT_TRUE(c.program.strata[c.program.relations[p].stratum].recursive);
  EXPECT_FALSE(c.program.strata[c.program.relations[q].stratum].recursive);
}

TEST(AnalysisTest, UngroundedHeadVariable) {
  Checked c = Check(".decl p(x: number)\n.decl q(x: number, y: number)\nq(x, y) :- p(x).\n");
  const Diagnostic& d = OnlyError(c);
  EXPECT_EQ(d.message, "variable 'y' is not grounded in the rule head");
  EXPECT_EQ(d.location.line, 3);
  EXPECT_EQ(d.location.column, 6);
  EXPECT_NE(d.help.find("positive body atom"), std::string::npos);
  EXPECT_NE(c.rendered.find(" 3 | q(x, y) :- p(x).\n   |      ^"), std::string::npos) << c.rendered;
}

TEST(AnalysisTest, UngroundedInNegationAndComparison) {
  Checked neg = Check(".decl p(x: number)\n.decl q(x: number)\np(1).\nq(1) :- !p(y).\n");
  const Diagnostic& d1 = OnlyError(neg);
  EXPECT_NE(d1.message.find("'y' is not grounded in the negation of 'p'"), std::string::npos);
  EXPECT_EQ(d1.location.line, 4);
  EXPECT_EQ(d1.location.column, 12);
  Checked cmp = Check(".decl p(x: number)\n.decl q(x: number)\nq(x) :- p(x), y > 2.\n");
  const Diagnostic& d2 = OnlyError(cmp);
  EXPECT_NE(d2.message.find("'y' is not grounded in a comparison"), std::string::npos);
  EXPECT_EQ(d2.location.column, 15);
}

TEST(AnalysisTest, MatchAndContainsTakeGroundedSymbolsAndAPatternThatCompiles) {
  Checked ok = Check(
      ".decl c(x: symbol)\n.decl q(x: symbol)\nq(x) :- c(x), match(\"a.*\", x), "
      "!contains(\"b\", x).\n");
  EXPECT_FALSE(ok.diagnostics.HasErrors()) << ok.rendered;
  Checked bad = Check(".decl c(x: symbol)\n.decl q(x: symbol)\nq(x) :- c(x), match(\"(a\", x).\n");
  const Diagnostic& d1 = OnlyError(bad);
  EXPECT_NE(d1.message.find("invalid regular expression in 'match': missing )"), std::string::npos)
      << d1.message;
  EXPECT_EQ(d1.location.line, 3);
  EXPECT_EQ(d1.location.column, 21);
  Checked number =
      Check(".decl n(x: number)\n.decl q(x: number)\nq(x) :- n(x), contains(\"1\", x).\n");
  const Diagnostic& d2 = OnlyError(number);
  EXPECT_EQ(d2.message, "type mismatch: the text of 'contains' is a number, not a symbol");
  EXPECT_EQ(d2.location.column, 29);
  Checked free = Check(".decl c(x: symbol)\n.decl q(x: symbol)\nq(x) :- c(x), match(p, x).\n");
  EXPECT_NE(OnlyError(free).message.find("'p' is not grounded in 'match'"), std::string::npos)
      << free.rendered;
  Checked wild = Check(".decl c(x: symbol)\n.decl q(x: symbol)\nq(x) :- c(x), !contains(_, x).\n");
  EXPECT_EQ(OnlyError(wild).message, "'_' in 'contains'");
}

TEST(AnalysisTest, ARelationNamedContainsIsThatRelationWhereItIsDeclared) {
  // A knowledge base's contains(kitchen, mug) facts: the name is the relation's.
  Checked c = Check(
      ".decl contains(room: symbol, thing: symbol)\n.decl q(r: symbol)\n"
      "q(R) :- contains(R, \"mug\"), !contains(R, \"cup\").\n");
  EXPECT_FALSE(c.diagnostics.HasErrors()) << c.rendered;
  ASSERT_EQ(c.program.program.clauses.size(), 1u);
  const auto& body = c.program.program.clauses[0].body;
  ASSERT_EQ(body.size(), 2u);
  EXPECT_EQ(body[0].kind, Literal::Kind::kAtom);
  EXPECT_EQ(body[0].atom.relation, "contains");
  EXPECT_EQ(body[1].kind, Literal::Kind::kNegatedAtom);
  EXPECT_EQ(ToString(body[1]), "!contains(R, \"cup\")");
  // Inside an aggregate too.
  Checked counted = Check(
      ".decl contains(room: symbol, thing: symbol)\n.decl room(r: symbol)\n"
      ".decl q(r: symbol, n: number)\nq(R, N) :- room(R), N = count : { contains(R, _) }.\n");
  EXPECT_FALSE(counted.diagnostics.HasErrors()) << counted.rendered;
  // Another number of arguments, undeclared: what the constraint takes.
  Checked three = Check(".decl c(x: symbol)\n.decl q(x: symbol)\nq(x) :- c(x), match(x, x, x).\n");
  EXPECT_EQ(OnlyError(three).message, "'match' takes 2 arguments, given 3");
}

TEST(AnalysisTest, SubtypesAreCheckedWhereAVariablePassesAValueOnAsSouffleDoes) {
  const std::string types =
      ".type A <: number\n.type B <: number\n.type A1 <: A\n.type Same = A\n"
      ".decl a(x: A)\n.decl b(x: B)\n.decl a1(x: A1)\n.decl n(x: number)\n.decl s(x: Same)\n";
  // A sibling subtype, and a primitive into a subtype, are refused.
  Checked sibling = Check(types + "b(X) :- a(X).\n");
  const Diagnostic& d1 = OnlyError(sibling);
  EXPECT_EQ(d1.message,
            "type mismatch: attribute 1 ('x') of 'b' has type B, given 'X' of type A (from 'a' "
            "attribute 1)");
  EXPECT_EQ(d1.location.line, 10);
  EXPECT_EQ(d1.location.column, 3);
  Checked primitive = Check(types + "a(X) :- n(X).\n");
  EXPECT_NE(OnlyError(primitive).message.find("has type A, given 'X' of type number"),
            std::string::npos);
  Checked both = Check(types + "n(X) :- a(X), b(X).\n");
  EXPECT_EQ(OnlyError(both).message,
            "type mismatch: variable 'X' has type B here but type A in 'a' attribute 1");
  // Through X = Y, and inside an aggregate's body.
  Checked equal = Check(types + "b(X) :- a(Y), X = Y.\n");
  EXPECT_NE(OnlyError(equal).message.find("of 'b' has type B, given 'X' of type A"),
            std::string::npos);
  Checked joined = Check(types + "n(X) :- a(X), b(Y), X = Y.\n");
  EXPECT_NE(OnlyError(joined).message.find("variable"), std::string::npos) << joined.rendered;
  Checked counted = Check(types + "n(C) :- n(C), C = count : { a(X), b(X) }.\n");
  EXPECT_NE(OnlyError(counted).message.find("variable 'X' has type B here but type A"),
            std::string::npos);
  Checked negated = Check(types + "n(X) :- n(X), !a(X).\n");
  EXPECT_NE(OnlyError(negated).message.find("of 'a' has type A, given 'X' of type number"),
            std::string::npos);
  // Widening, narrowing by a join, aliases, constants and arithmetic pass.
  for (const char* ok :
       {"n(X) :- a(X).", "a(X) :- a1(X).", "a1(X) :- a(X), a1(X).", "s(X) :- a(X).",
        "a(X) :- s(X).", "a(1).", "a(X + 1) :- a(X).", "n(X) :- a(X), n(X).",
        "a(X) :- a1(Y), X = Y.", "n(C) :- n(C), C = count : { a(X), a1(X) }."}) {
    Checked c = Check(types + ok + "\n");
    EXPECT_FALSE(c.diagnostics.HasErrors()) << ok << "\n" << c.rendered;
  }
}

TEST(AnalysisTest, AUnionIsASupertypeOfEachMemberAsInSouffle) {
  const std::string types =
      ".type A <: symbol\n.type B <: symbol\n.type C <: symbol\n.type B1 <: B\n"
      ".type AB = A | B\n.type BC = B | C\n"
      ".decl a(x: A)\n.decl b(x: B)\n.decl b1(x: B1)\n.decl c(x: C)\n"
      ".decl ab(x: AB)\n.decl bc(x: BC)\n.decl s(x: symbol)\n";
  Checked graph = Check(types);
  ASSERT_FALSE(graph.diagnostics.HasErrors()) << graph.rendered;
  const AnalyzedProgram& p = graph.program;
  EXPECT_TRUE(p.IsSubtype("A", "AB"));
  EXPECT_TRUE(p.IsSubtype("B1", "AB"));
  EXPECT_TRUE(p.IsSubtype("B1", "BC"));
  EXPECT_TRUE(p.IsSubtype("AB", "symbol"));
  EXPECT_FALSE(p.IsSubtype("AB", "A"));
  EXPECT_FALSE(p.IsSubtype("C", "AB"));
  EXPECT_EQ(p.CommonSubtypes(std::vector<std::string>{"AB", "BC"}),
            (std::vector<std::string>{"B", "B1"}));
  // A member widens into the union and the union into its primitive; two
  // unions meet in the members they share.
  for (const char* ok :
       {"ab(X) :- a(X).", "ab(X) :- b1(X).", "s(X) :- ab(X).", "b(X) :- ab(X), bc(X).",
        "ab(X) :- bc(X), b(X).", "a(X) :- ab(X), a(X)."}) {
    Checked c = Check(types + ok + "\n");
    EXPECT_FALSE(c.diagnostics.HasErrors()) << ok << "\n" << c.rendered;
  }
  // The union is not its member, nor another union's.
  Checked narrowing = Check(types + "a(X) :- ab(X).\n");
  EXPECT_NE(OnlyError(narrowing).message.find("of 'a' has type A, given 'X' of type AB"),
            std::string::npos);
  Checked other = Check(types + "bc(X) :- ab(X).\n");
  EXPECT_NE(OnlyError(other).message.find("has type BC, given 'X' of type AB"), std::string::npos);
  Checked meet = Check(types + "a(X) :- ab(X), bc(X).\n");
  EXPECT_NE(OnlyError(meet).message.find("given 'X' of type AB & BC"), std::string::npos);
  Checked disjoint = Check(types + "s(X) :- ab(X), c(X).\n");
  EXPECT_EQ(OnlyError(disjoint).message,
            "type mismatch: variable 'X' has type C here but type AB in 'ab' attribute 1");
}

TEST(AnalysisTest, AUnionsMembersAreOfOnePrimitiveAndDeclared) {
  Checked mixed = Check(".type A <: symbol\n.type N <: number\n.type U = A | N\n");
  const Diagnostic& d = OnlyError(mixed);
  EXPECT_EQ(d.message, "union type 'U' mixes symbol (A) and number (N) members");
  EXPECT_EQ(d.location.line, 3);
  EXPECT_EQ(d.location.column, 15);
  Checked unknown = Check(".type A <: symbol\n.type U = A | Nope\n");
  EXPECT_EQ(OnlyError(unknown).message, "unknown type 'Nope'");
  EXPECT_EQ(OnlyError(unknown).location.column, 15);
  // A primitive may be a member.
  Checked primitive = Check(".type N <: number\n.type U = N | number\n.decl u(x: U)\nu(1).\n");
  EXPECT_FALSE(primitive.diagnostics.HasErrors()) << primitive.rendered;
}

TEST(AnalysisTest, AUnionWithABadMemberIsOneErrorAndACycleIsNamed) {
  Checked unknown =
      Check(".type A <: symbol\n.type U = A | Nope\n.decl a(x: A)\n.decl u(x: U)\nu(X) :- a(X).\n");
  EXPECT_EQ(OnlyError(unknown).message, "unknown type 'Nope'");
  Checked itself = Check(".type A <: symbol\n.type U = A | U\n");
  EXPECT_EQ(OnlyError(itself).message, "union type 'U' contains itself through 'U'");
  EXPECT_EQ(OnlyError(itself).location.column, 15);
  Checked through =
      Check(".type A <: symbol\n.type B <: symbol\n.type U = A | V\n.type V = B | U\n");
  ASSERT_FALSE(through.diagnostics.diagnostics().empty());
  EXPECT_EQ(through.diagnostics.diagnostics()[0].message,
            "union type 'U' contains itself through 'V'");
}

TEST(AnalysisTest, WordOperatorsTakeNumbersOnly) {
  Checked f = Check(".decl r(x: float)\nr(1.5 band 1.0).\n");
  EXPECT_EQ(OnlyError(f).message, "'band' is not defined on floats");
  Checked n = Check(".decl r(x: float)\nr(bnot 2.0).\n");
  EXPECT_EQ(OnlyError(n).message, "'bnot' applied to a float");
  Checked s = Check(".decl r(x: number)\nr(lnot \"a\").\n");
  EXPECT_EQ(OnlyError(s).message, "'lnot' applied to a symbol");
  // Integer literals under a word operator are numbers, also in a float context.
  Checked lit = Check(".decl r(x: float)\nr(1 band 3).\n");
  EXPECT_NE(OnlyError(lit).message.find("type mismatch"), std::string::npos) << lit.rendered;
  Checked ok =
      Check(".decl r(x: number)\nr(X bshl 2) :- r(X), lnot (X band 1) = 1, (X bor 1) > 0.\n");
  EXPECT_FALSE(ok.diagnostics.HasErrors()) << ok.rendered;
}

TEST(AnalysisTest, UnsignedIsAPrimitiveOfItsOwn) {
  Checked ok = Check(
      ".decl s(x: unsigned)\n.type Id <: unsigned\n.decl i(x: Id)\ns(1). s(2 band 3). s(bnot 0).\n"
      "s(X % 2 + 1) :- s(X), X > 0.\ni(as(X, Id)) :- s(X).\n");
  EXPECT_FALSE(ok.diagnostics.HasErrors()) << ok.rendered;
  Checked mixed = Check(".decl s(x: unsigned)\n.decl r(x: number)\nr(X) :- s(X).\n");
  EXPECT_EQ(OnlyError(mixed).message,
            "type mismatch: attribute 1 ('x') of 'r' is a number, given an unsigned");
  Checked negative = Check(".decl s(x: unsigned)\ns(-1).\n");
  EXPECT_EQ(OnlyError(negative).message, "negative constant -1 for an unsigned");
  Checked minus = Check(".decl s(x: unsigned)\ns(-X) :- s(X).\n");
  EXPECT_EQ(OnlyError(minus).message, "unary minus applied to an unsigned");
  Checked sum = Check(".decl s(x: unsigned)\n.decl n(x: number)\ns(X + Y) :- s(X), n(Y).\n");
  EXPECT_EQ(OnlyError(sum).help, "convert one side with to_unsigned(X) or to_number(X)");
}

TEST(AnalysisTest, UnstratifiableNegationNamesTheCycle) {
  Checked c = Check(
      ".decl a(x: number)\n.decl b(x: number)\n.decl base(x: number)\n"
      "a(x) :- base(x), !b(x).\nb(x) :- a(x).\n");
  const Diagnostic& d = OnlyError(c);
  EXPECT_NE(d.message.find("unstratifiable negation of 'b'"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("a -> !b -> a"), std::string::npos) << d.message;
  EXPECT_EQ(d.location.line, 4);
  EXPECT_EQ(d.location.column, 19);
}

TEST(AnalysisTest, AggregationThroughRecursionIsRejected) {
  Checked c =
      Check(".decl a(x: number)\na(n + 1) :- a(n), n < 3.\na(n) :- n = count : { a(_) }.\n");
  const Diagnostic& d = OnlyError(c);
  EXPECT_NE(d.message.find("unstratifiable aggregation over 'a'"), std::string::npos) << d.message;
}

TEST(AnalysisTest, ArityAndTypeMismatches) {
  Checked arity = Check(".decl p(x: number, y: number)\n.decl q(x: number)\nq(x) :- p(x).\n");
  const Diagnostic& d1 = OnlyError(arity);
  EXPECT_EQ(d1.message, "arity mismatch: relation 'p' has 2 attributes but is used here with 1");
  EXPECT_EQ(d1.location.column, 9);
  Checked type = Check(".decl p(x: number)\n.decl s(x: symbol)\ns(x) :- p(x).\n");
  const Diagnostic& d2 = OnlyError(type);
  EXPECT_NE(d2.message.find("type mismatch"), std::string::npos) << d2.message;
  EXPECT_EQ(d2.location.line, 3);
  Checked constant = Check(".decl p(x: number)\np(\"a\").\n");
  EXPECT_NE(OnlyError(constant).message.find("is a number, given a symbol"), std::string::npos);
  Checked arith = Check(".decl s(x: symbol)\n.decl t(x: symbol)\nt(y) :- s(x), y = x + \"b\".\n");
  EXPECT_NE(OnlyError(arith).help.find("cat("), std::string::npos);
}

TEST(AnalysisTest, UnknownRelationSuggestsTheClosestName) {
  Checked c = Check(".decl edge(x: number, y: number)\n.decl p(x: number)\np(x) :- egde(x, _).\n");
  const Diagnostic& d = OnlyError(c);
  EXPECT_EQ(d.message, "relation 'egde' is not declared (did you mean 'edge'?)");
  EXPECT_EQ(d.location.line, 3);
  EXPECT_EQ(d.location.column, 9);
}

TEST(AnalysisTest, RedeclarationAndUnknownTypeAndFunctor) {
  Checked re = Check(".decl p(x: number)\n.decl p(x: number)\n");
  const Diagnostic& d = OnlyError(re);
  EXPECT_NE(d.message.find("declared twice (first at t.dl:1:7)"), std::string::npos) << d.message;
  EXPECT_EQ(d.location.line, 2);
  Checked ty = Check(".decl p(x: nubmer)\n");
  EXPECT_NE(OnlyError(ty).message.find("did you mean 'number'"), std::string::npos);
  Checked fn = Check(".decl p(x: float)\np(y) :- p(x), y = @dist(x).\n");
  EXPECT_NE(OnlyError(fn).message.find("functor '@dist' is not declared"), std::string::npos);
}

// Found by tools/fuzz (fuzz_rules_program, ASan): a built-in functor of fixed
// argument types called with more arguments than it has types read past its
// type list while resolving them, after the arity error was reported.
TEST(AnalysisTest, ABuiltinFunctorWithTooManyArgumentsIsOneArityError) {
  Checked c = Check(
      ".decl w(s: symbol)\n.decl t(s: symbol)\n"
      "t(substr(W, 3, W, 3, 10)) :- w(W).\n");
  EXPECT_NE(OnlyError(c).message.find("functor 'substr' takes"), std::string::npos) << c.rendered;
  EXPECT_NE(OnlyError(c).message.find("given 5"), std::string::npos) << c.rendered;
}

// Found by tools/fuzz (fuzz_rules_query): a '_' inside an expression (q(-_),
// X = -_) passed the analysis and failed later as an internal error ("a
// literal could not be scheduled", "wildcard compiled as a value").
TEST(AnalysisTest, AWildcardInsideAnExpressionIsAnError) {
  for (const char* body :
       {"q(-_)", "q(X), X = -_", "q(X), X = _ + 1", "q(X), X = sum _ : { q(_) }"}) {
    Checked c = Check(std::string(".decl q(x: number)\n.decl r()\nr() :- ") + body + ".\n");
    EXPECT_NE(OnlyError(c).message.find("'_' inside an expression"), std::string::npos)
        << body << "\n"
        << c.rendered;
  }
  EXPECT_FALSE(Check(".decl q(x: number)\n.decl r()\nr() :- q(_), 1 = count : { q(_) }.\n")
                   .diagnostics.HasErrors());
}

TEST(AnalysisTest, SingletonVariableIsAWarning) {
  Checked c = Check(".decl p(x: number, y: number)\n.decl q(x: number)\nq(x) :- p(x, y).\n");
  EXPECT_FALSE(c.diagnostics.HasErrors()) << c.rendered;
  ASSERT_EQ(c.diagnostics.diagnostics().size(), 1u);
  const Diagnostic& w = c.diagnostics.diagnostics()[0];
  EXPECT_EQ(w.severity, Diagnostic::Severity::kWarning);
  EXPECT_EQ(w.message, "variable 'y' occurs only once in this rule");
  EXPECT_EQ(w.location.column, 14);
}

// Every instance of a component is analysed, but a problem of the body they
// share is one diagnostic; one that names the instance's relation is its own.
TEST(AnalysisTest, AComponentBodysProblemIsReportedOncePerPlace) {
  Checked c = Check(
      ".comp C {\n  .decl s(x: number)\n  .decl r(x: number)\n  s(1).\n  r(1) :- s(y).\n}\n"
      ".init a = C\n.init b = C\n");
  EXPECT_FALSE(c.diagnostics.HasErrors()) << c.rendered;
  ASSERT_EQ(c.diagnostics.diagnostics().size(), 1u) << c.rendered;
  EXPECT_EQ(c.diagnostics.diagnostics()[0].location.line, 5);
  EXPECT_GE(c.program.RelationId("a.r"), 0);
  EXPECT_GE(c.program.RelationId("b.r"), 0);
}

// The clauses a `;` rule becomes each hold only some of its occurrences;
// singletons are counted over the rule as written (plausibility.dl's
// sight_blocked and outranks rules warned falsely when counted per clause).
TEST(AnalysisTest, SingletonsAreCountedOverTheWholeDisjunctiveRule) {
  Checked c = Check(
      ".decl p(x: number)\n.decl q(x: number, y: number)\n"
      "p(A) :- q(A, MB), (A = 0 ; A = MB ; q(A, X), X > 1 ; q(A, Z)).\n");
  EXPECT_FALSE(c.diagnostics.HasErrors()) << c.rendered;
  // MB: once in the common part, once in an alternative. X: twice in one
  // alternative. Z: once in the whole rule, and reported once, not once
  // per clause.
  ASSERT_EQ(c.diagnostics.diagnostics().size(), 1u) << c.rendered;
  const Diagnostic& w = c.diagnostics.diagnostics()[0];
  EXPECT_EQ(w.severity, Diagnostic::Severity::kWarning);
  EXPECT_EQ(w.message, "variable 'Z' occurs only once in this rule");
  EXPECT_EQ(w.location.ToString(), "t.dl:3:59");
}

TEST(AnalysisTest, FindSingletonVariablesKeepsRulesApart) {
  DiagnosticList d;
  Program p = ParseProgramText(
      "a(X) :- b(X, Y) ; c(X).\na(X) :- b(X, Y), c(Y).\na(_X) :- b(1, _Y).\n", "t.dl", d);
  ASSERT_FALSE(d.HasErrors());
  ASSERT_EQ(p.clauses.size(), 4u);
  std::vector<SingletonVariable> s = FindSingletonVariables(p.clauses);
  // Only the first rule's Y; the second rule's Y does not rescue it, and
  // names starting with '_' are exempt.
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].name, "Y");
  EXPECT_EQ(s[0].location.ToString(), "t.dl:1:14");
}

TEST(AnalysisTest, ArityMismatchPointsAtTheDeclarationOrSpellsItOut) {
  Checked c = Check(".decl e(a: number, b: symbol)\n.decl f(a: number)\nf(x) :- e(x).\n");
  const Diagnostic& located = OnlyError(c);
  EXPECT_EQ(located.location.ToString(), "t.dl:3:9");
  EXPECT_EQ(located.help, "match its declaration at t.dl:1:7");
  // A declaration without a location (made by the host, as a database's
  // relations are): nothing to point at, so the help gives the signature.
  DiagnosticList d;
  Program p = ParseProgramText(".decl f(a: number)\nf(x) :- e(x).\n", "t.dl", d);
  Declaration host;
  host.name = "e";
  host.attributes = {{"a", "number", {}}, {"b", "symbol", {}}};
  p.declarations.push_back(host);
  Analyze(std::move(p), d);
  ASSERT_EQ(d.error_count(), 1u);
  EXPECT_EQ(d.diagnostics()[0].help, "match its declaration, e(a: number, b: symbol)");
}

TEST(AnalysisTest, CollectsSeveralErrorsInOneFile) {
  Checked c = Check(
      ".decl p(x: number)\n.decl q(x: number)\nq(y) :- p(x).\nq(x) :- r(x).\nq(x) :- p(x, x).\n");
  EXPECT_EQ(c.diagnostics.error_count(), 3u) << c.rendered;
}

TEST(AnalysisTest, IntegerLiteralsAdaptToFloatContext) {
  Checked c = Check(".decl f(x: float)\n.decl g(x: float)\ng(y) :- f(x), y = x * 2 + 1, x > 0.\n");
  EXPECT_FALSE(c.diagnostics.HasErrors()) << c.rendered;
  EXPECT_EQ(c.program.clause_types[0].variables.at("y"), kb::ColumnType::kFloat);
}

}  // namespace
}  // namespace semloc::rules

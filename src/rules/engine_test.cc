#include "rules/engine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "common/error.h"
#include "rules/provenance.h"
#include "rules/test_harness.h"

namespace semloc::rules {
namespace {

using testing::Harness;
using Rows = std::set<std::string>;

TEST(EngineTest, TransitiveClosureLinearAndNonLinear) {
  for (const char* rule :
       {"path(x, z) :- path(x, y), edge(y, z).", "path(x, z) :- path(x, y), path(y, z)."}) {
    Harness h(std::string(".decl edge(x: number, y: number)\n.decl path(x: number, y: number)\n"
                          "path(x, y) :- edge(x, y).\n") +
              rule);
    h.Facts("edge", "1\t2\n2\t3\n3\t4\n4\t2\n");
    h.Run();
    EXPECT_EQ(h.Rows("path"), (Rows{"1,2", "1,3", "1,4", "2,2", "2,3", "2,4", "3,2", "3,3", "3,4",
                                    "4,2", "4,3", "4,4"}))
        << rule;
  }
}

TEST(EngineTest, MatchAndContainsFilterSymbolsAsSouffleDoes) {
  Harness h(
      ".decl c(x: symbol)\n.decl m(x: symbol)\n.decl nm(x: symbol)\n.decl k(x: symbol)\n"
      ".decl nk(x: symbol)\n.decl p(x: symbol)\n.decl mp(x: symbol, y: symbol)\n"
      "m(x) :- c(x), match(\"door.*\", x).\n"
      "nm(x) :- c(x), !match(\"door.*\", x).\n"
      "k(x) :- c(x), contains(\"plug\", x).\n"
      "nk(x) :- c(x), !contains(\"plug\", x).\n"
      // A pattern computed from data, and one that does not compile (no match).
      "mp(x, y) :- p(y), c(x), match(cat(y, \"_[a-z]\"), x).\n");
  h.Facts("c", "doorplate_a\ndoorplate_b\nfire_plug\nfront_door\n");
  h.Facts("p", "doorplate\nfire\n(\n");
  h.Run();
  EXPECT_EQ(h.Rows("m"), (Rows{"doorplate_a", "doorplate_b"}));
  EXPECT_EQ(h.Rows("nm"), (Rows{"fire_plug", "front_door"}));
  EXPECT_EQ(h.Rows("k"), (Rows{"fire_plug"}));
  EXPECT_EQ(h.Rows("nk"), (Rows{"doorplate_a", "doorplate_b", "front_door"}));
  EXPECT_EQ(h.Rows("mp"), (Rows{"doorplate_a,doorplate", "doorplate_b,doorplate"}));
}

TEST(EngineTest, SelfRecursionTerminatesAndSetSemantics) {
  Harness h(".decl p(x: number)\np(1). p(1). p(2).\np(x) :- p(x).\n");
  h.Run();
  EXPECT_EQ(h.Rows("p"), (Rows{"1", "2"}));
}

TEST(EngineTest, MutualRecursionAndNegationOfRecursiveRelation) {
  Harness h(
      ".decl n(x: number)\n.decl even(x: number)\n.decl odd(x: number)\n.decl notodd(x: number)\n"
      "n(0). n(1). n(2). n(3). n(4).\neven(0).\nodd(y) :- even(x), n(y), y = x + 1.\n"
      "even(y) :- odd(x), n(y), y = x + 1.\nnotodd(x) :- n(x), !odd(x).\n");
  h.Run();
  EXPECT_EQ(h.Rows("even"), (Rows{"0", "2", "4"}));
  EXPECT_EQ(h.Rows("odd"), (Rows{"1", "3"}));
  EXPECT_EQ(h.Rows("notodd"), (Rows{"0", "2", "4"}));
}

TEST(EngineTest, NegationWithConstantsAndWildcards) {
  Harness h(
      ".decl e(x: symbol, y: symbol)\n.decl s(x: symbol)\n.decl a(x: symbol)\n.decl b(x: symbol)\n"
      "a(x) :- s(x), !e(x, _).\nb(x) :- s(x), !e(x, \"c\").\n");
  h.Facts("e", "p\tc\nq\td\n");
  h.Facts("s", "p\nq\nr\n");
  h.Run();
  EXPECT_EQ(h.Rows("a"), (Rows{"r"}));
  EXPECT_EQ(h.Rows("b"), (Rows{"q", "r"}));
}

TEST(EngineTest, ArithmeticPrecedenceLimitsAndWrapping) {
  Harness h(
      ".decl r(name: symbol, v: number)\n"
      "r(\"prec\", 2 + 3 * 4 ^ 2 / 8).\nr(\"neg\", -2 ^ 2).\nr(\"right\", 2 ^ 3 ^ 2).\n"
      "r(\"mod\", -7 % 3).\nr(\"max\", 9223372036854775807).\nr(\"min\", -9223372036854775808).\n"
      "r(\"wrap\", x + 1) :- r(\"max\", x).\nr(\"div0\", x / 0) :- r(\"max\", x).\n"
      "r(\"hex\", 0x10).\n");
  h.Run();
  EXPECT_EQ(h.Rows("r"), (Rows{"prec,8", "neg,-4", "right,512", "mod,-1", "max,9223372036854775807",
                               "min,-9223372036854775808", "wrap,-9223372036854775808", "hex,16"}));
}

TEST(EngineTest, BitwiseShiftAndLogicalOperatorsAsInSouffle) {
  Harness h(
      ".decl r(name: symbol, v: number)\n"
      "r(\"band\", 12 band 10).\nr(\"bor\", 12 bor 3).\nr(\"bxor\", 12 bxor 10).\n"
      "r(\"bnot\", bnot 0).\nr(\"bshl\", 1 bshl 4).\nr(\"bshr\", -16 bshr 2).\n"
      "r(\"bshru\", -1 bshru 60).\nr(\"count64\", 1 bshl 65).\n"
      "r(\"land\", 2 land 3).\nr(\"land0\", 2 land 0).\nr(\"lor\", 0 lor 5).\n"
      "r(\"lxor\", 1 lxor 1).\nr(\"lnot\", lnot 7).\nr(\"lnot0\", lnot 0).\n"
      // Looser than + and -: (1 + 2) band 3; band tighter than bor; land than lor.
      "r(\"p1\", 1 + 2 band 3).\nr(\"p2\", 1 bor 2 band 3).\nr(\"p3\", 1 lor 0 land 0).\n"
      // Prefix bnot binds like unary minus: (bnot 1) + 1.
      "r(\"p4\", bnot 1 + 1).\nr(\"p5\", 6 bshl 1 + 1).\n"
      "r(\"var\", x bxor 1) :- r(\"band\", x).\n");
  h.Run();
  EXPECT_EQ(h.Rows("r"),
            (Rows{"band,8",    "bor,15", "bxor,6",  "bnot,-1", "bshl,16", "bshr,-4", "bshru,15",
                  "count64,2", "land,1", "land0,0", "lor,1",   "lxor,0",  "lnot,0",  "lnot0,1",
                  "p1,3",      "p2,3",   "p3,1",    "p4,-1",   "p5,24",   "var,9"}));
}

TEST(EngineTest, FloatsAndBuiltinFunctors) {
  Harness h(
      ".decl f(x: float)\n.decl out(k: symbol, v: float)\n.decl s(k: symbol, v: symbol)\n"
      ".decl n(k: symbol, v: number)\n"
      "f(2.25).\nout(\"sqrt\", sqrt(x)) :- f(x).\nout(\"half\", x / 2) :- f(x).\n"
      "out(\"floor\", floor(x)) :- f(x).\nout(\"ceil\", ceil(x)) :- f(x).\n"
      "out(\"atan2\", atan2(0.0, 1.0)).\nout(\"max\", max(1.5, x, 0.5)) :- f(x).\n"
      "s(\"cat\", cat(\"ab\", \"cd\", \"e\")).\ns(\"substr\", substr(\"hello\", 1, 3)).\n"
      "s(\"str\", to_string(42)).\ns(\"fstr\", to_string(x)) :- f(x).\n"
      "n(\"len\", strlen(\"hello\")).\nn(\"num\", to_number(\"-17\")).\n"
      "n(\"bad\", to_number(\"x1\")).\nn(\"abs\", abs(-5)).\nn(\"min\", min(3, 1, 2)).\n"
      "n(\"ftoi\", ftoi(x)) :- f(x).\n");
  h.Run();
  EXPECT_EQ(h.Rows("out"),
            (Rows{"sqrt,1.5", "half,1.125", "floor,2", "ceil,3", "atan2,0", "max,2.25"}));
  EXPECT_EQ(h.Rows("s"), (Rows{"cat,abcde", "substr,ell", "str,42", "fstr,2.250000"}));
  EXPECT_EQ(h.Rows("n"), (Rows{"len,5", "num,-17", "abs,5", "min,1", "ftoi,2"}));
}

TEST(EngineTest, AggregatesIncludingEmptyAndCorrelated) {
  Harness h(
      ".decl v(g: symbol, x: number)\n.decl g(g: symbol)\n.decl none(x: number)\n"
      ".decl c(g: symbol, n: number)\n.decl total(n: number)\n.decl sm(g: symbol, n: number)\n"
      ".decl mn(g: symbol, n: number)\n.decl mx(n: number)\n.decl avg(g: symbol, m: float)\n"
      ".decl empty_count(n: number)\n.decl empty_min(n: number)\n.decl empty_mean(m: float)\n"
      ".decl empty_sum(n: number)\n"
      "c(k, n) :- g(k), n = count : { v(k, _) }.\ntotal(n) :- n = count : v(_, _).\n"
      "sm(k, s) :- g(k), s = sum x : { v(k, x) }.\nmn(k, m) :- g(k), m = min x : { v(k, x) }.\n"
      "mx(m) :- m = max x : v(_, x).\navg(k, m) :- g(k), m = mean x : { v(k, x) }.\n"
      "empty_count(n) :- n = count : { none(_) }.\nempty_min(n) :- n = min x : { none(x) }.\n"
      "empty_mean(m) :- m = mean x : { none(x) }.\nempty_sum(s) :- s = sum x : { none(x) }.\n");
  h.Facts("v", "a\t1\na\t4\nb\t10\n");
  h.Facts("g", "a\nb\nc\n");
  h.Run();
  EXPECT_EQ(h.Rows("c"), (Rows{"a,2", "b,1", "c,0"}));
  EXPECT_EQ(h.Rows("total"), (Rows{"3"}));
  EXPECT_EQ(h.Rows("sm"), (Rows{"a,5", "b,10", "c,0"}));
  EXPECT_EQ(h.Rows("mn"), (Rows{"a,1", "b,10"}));  // no tuple for the empty group c
  EXPECT_EQ(h.Rows("mx"), (Rows{"10"}));
  EXPECT_EQ(h.Rows("avg"), (Rows{"a,2.5", "b,10"}));
  EXPECT_EQ(h.Rows("empty_count"), (Rows{"0"}));
  EXPECT_EQ(h.Rows("empty_min"), Rows{});
  EXPECT_EQ(h.Rows("empty_mean"), Rows{});
  EXPECT_EQ(h.Rows("empty_sum"), (Rows{"0"}));
}

TEST(EngineTest, DisjunctionAndMultipleHeads) {
  Harness h(
      ".decl a(x: number)\n.decl b(x: number)\n.decl c(x: number)\n.decl d(x: number)\n"
      "a(1). b(2).\nc(x), d(x) :- a(x) ; b(x).\n");
  h.Run();
  EXPECT_EQ(h.Rows("c"), (Rows{"1", "2"}));
  EXPECT_EQ(h.Rows("d"), (Rows{"1", "2"}));
}

TEST(EngineTest, UserDefinedFunctorsFromRegistry) {
  FunctorRegistry functors;
  functors.RegisterFloat("dist", 4, [](std::span<const double> a) -> std::optional<double> {
    return std::hypot(a[2] - a[0], a[3] - a[1]);
  });
  functors.Register("tag", {kb::ColumnType::kSymbol}, kb::ColumnType::kSymbol,
                    [](std::span<const kb::Word> a, kb::SymbolTable& s) -> std::optional<kb::Word> {
                      std::string t = "<" + std::string(s.Text(kb::ToSymbol(a[0]))) + ">";
                      return kb::FromSymbol(s.Intern(t));
                    });
  functors.RegisterFloat("inv", 1, [](std::span<const double> a) -> std::optional<double> {
    if (a[0] == 0) return std::nullopt;
    return 1 / a[0];
  });
  Harness h(
      ".functor dist(x1: float, y1: float, x2: float, y2: float): float\n"
      ".functor tag(s: symbol): symbol\n.functor inv(x: float): float\n"
      ".decl p(x: float)\n.decl d(v: float)\n.decl t(s: symbol)\n.decl i(v: float)\n"
      "p(0.0). p(2.0).\nd(@dist(0.0, 0.0, 3.0, 4.0)).\nt(@tag(\"a\")).\ni(@inv(x)) :- p(x).\n",
      {}, &functors);
  h.Run();
  EXPECT_EQ(h.Rows("d"), (Rows{"5"}));
  EXPECT_EQ(h.Rows("t"), (Rows{"<a>"}));
  EXPECT_EQ(h.Rows("i"), (Rows{"0.5"}));  // undefined for 0: no tuple
}

TEST(EngineTest, MissingOrMismatchedFunctorIsAnInputError) {
  AnalyzedProgram program =
      testing::AnalyzeText(".functor f(x: float): float\n.decl p(x: float)\np(@f(1.0)).\n");
  kb::Database db;
  try {
    Engine engine(program, db);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("no implementation is registered"), std::string::npos);
  }
  FunctorRegistry wrong;
  wrong.Register("f", {kb::ColumnType::kNumber}, kb::ColumnType::kFloat,
                 [](std::span<const kb::Word>, kb::SymbolTable&) { return kb::Word{0}; });
  kb::Database db2;
  EXPECT_THROW(Engine(program, db2, {}, &wrong), Error);
}

// The message of the limit error that running `text` with `options` stops
// at ("" and a failure when it runs to the end).
std::string LimitMessage(const std::string& text, const EngineOptions& options) {
  Harness h(text, options);
  try {
    h.Run();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kLimit);
    return e.what();
  }
  ADD_FAILURE() << "expected a limit error";
  return "";
}

TEST(EngineTest, RunawayProgramsStopAtLimits) {
  const char* text = ".decl n(x: number)\nn(0).\nn(x + 1) :- n(x).\n";
  for (int which = 0; which < 3; ++which) {
    EngineOptions options;
    if (which == 0) options.max_iterations = 1000;
    if (which == 1) options.max_tuples = 5000;
    if (which == 2) options.timeout_seconds = 0.05;
    std::string m = LimitMessage(text, options);
    const char* flag = which == 0 ? "--max-iterations" : which == 1 ? "--max-tuples" : "--timeout";
    EXPECT_NE(m.find(flag), std::string::npos) << m;
    EXPECT_NE(m.find("t.dl:3:1"), std::string::npos) << m;
  }
  // A string that grows by one character an iteration adds one tuple a
  // round: neither max_tuples nor max_iterations would stop it before its
  // symbol text filled the memory (1e5 rounds hold 5 GB).
  EngineOptions options;
  options.max_symbol_bytes = 1 << 20;
  std::string m =
      LimitMessage(".decl s(x: symbol)\ns(\"a\").\ns(cat(x, \"a\")) :- s(x).\n", options);
  EXPECT_NE(m.find("more than 1 MiB of symbol text"), std::string::npos) << m;
  EXPECT_NE(m.find("t.dl:3:1"), std::string::npos) << m;
}

TEST(EngineTest, ProvenanceGivesProofTree) {
  EngineOptions options;
  options.provenance = true;
  Harness h(
      ".decl edge(x: number, y: number)\n.decl path(x: number, y: number)\n"
      "path(x, y) :- edge(x, y).\npath(x, z) :- path(x, y), edge(y, z).\n",
      options);
  h.Facts("edge", "1\t2\n2\t3\n");
  h.Run();
  const kb::Relation& path = h.engine().relation(h.program().RelationId("path"));
  uint32_t row = 0;
  for (; row < path.size(); ++row) {
    if (path.Row(row)[0] == 1 && path.Row(row)[1] == 3) break;
  }
  ASSERT_LT(row, path.size());
  ProofPrinter printer(h.program(), h.db(), h.engine().relations(), h.engine().provenance());
  std::string text = printer.Text(h.program().RelationId("path"), row, 10);
  EXPECT_EQ(text,
            "path(1, 3)  [rule t.dl:4:1: path(x, z) :- path(x, y), edge(y, z).]\n"
            "  path(1, 2)  [rule t.dl:3:1: path(x, y) :- edge(x, y).]\n"
            "    edge(1, 2)  [input fact]\n"
            "  edge(2, 3)  [input fact]\n");
  std::string shallow = printer.Text(h.program().RelationId("path"), row, 1);
  EXPECT_NE(shallow.find("..."), std::string::npos);
  nlohmann::json json = printer.Json(h.program().RelationId("path"), row, 10);
  EXPECT_EQ(json["premises"].size(), 2u);
  EXPECT_EQ(json["premises"][1]["input"], true);
}

// t(k) rests on t(k-1) twice (directly and through s), so its proof tree has
// about 2^k tuples at any depth: printing stops after kMaxSteps of them.
TEST(EngineTest, ProofOfExponentialSizeIsCutAfterMaxSteps) {
  EngineOptions options;
  options.provenance = true;
  Harness h(
      ".decl t(n: number)\n.decl s(n: number)\nt(0).\n"
      "t(n) :- t(m), s(m), n = m + 1, m < 40.\ns(n) :- t(n).\n",
      options);
  h.Run();
  int t = h.program().RelationId("t");
  const kb::Relation& rel = h.engine().relation(t);
  uint32_t row = 0;
  while (row < rel.size() && rel.Row(row)[0] != 40) ++row;
  ASSERT_LT(row, rel.size());
  ProofPrinter printer(h.program(), h.db(), h.engine().relations(), h.engine().provenance());
  std::string text = printer.Text(t, row, 64);
  size_t tuples = 0;
  for (size_t at = text.find("  [rule "); at != std::string::npos;
       at = text.find("  [rule ", at + 1)) {
    ++tuples;
  }
  EXPECT_EQ(tuples, static_cast<size_t>(ProofPrinter::kMaxSteps));
  EXPECT_NE(text.find("  ... (proof cut after 10000 tuples)\n"), std::string::npos);
  // The depth limit alone, far below kMaxSteps, prints the whole tree as before.
  EXPECT_EQ(printer.Text(t, row, 3).find("proof cut"), std::string::npos);

  nlohmann::json json = printer.Json(t, row, 64);
  size_t nodes = 0;
  bool noted = false;
  std::vector<const nlohmann::json*> stack = {&json};
  while (!stack.empty()) {
    const nlohmann::json& node = *stack.back();
    stack.pop_back();
    ++nodes;
    if (node.value("note", "") == "proof cut after 10000 tuples") noted = true;
    if (!node.contains("premises")) continue;  // an input fact
    for (const nlohmann::json& p : node["premises"]) stack.push_back(&p);
  }
  EXPECT_EQ(nodes, static_cast<size_t>(ProofPrinter::kMaxSteps));
  EXPECT_TRUE(noted);
}

// A naive reference evaluator for random programs over binary relations:
// rules h(x,y) :- a(x,y) | a(y,x) | a(x,w), b(w,y) | a(x,y), !b(x,y).
struct RandomRule {
  int head, a, b, form;
};

using Pairs = std::set<std::pair<int, int>>;

Pairs Apply(const RandomRule& r, const std::vector<Pairs>& rel) {
  Pairs out;
  for (auto [x, y] : rel[r.a]) {
    switch (r.form) {
      case 0:
        out.insert({x, y});
        break;
      case 1:
        out.insert({y, x});
        break;
      case 2:
        for (auto [w, z] : rel[r.b]) {
          if (w == y) out.insert({x, z});
        }
        break;
      case 3:
        if (!rel[r.b].count({x, y})) out.insert({x, y});
        break;
    }
  }
  return out;
}

TEST(EngineTest, SemiNaiveEqualsNaiveOnRandomPrograms) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const int inputs = 2, derived = 4;
    std::vector<RandomRule> rules;
    for (int h = inputs; h < inputs + derived; ++h) {
      int n = 1 + static_cast<int>(rng() % 3);
      for (int i = 0; i < n; ++i) {
        RandomRule r{h, static_cast<int>(rng() % (h + 1)), 0, static_cast<int>(rng() % 4)};
        // Negated relations must be strictly lower (stratified); positive ones up to h.
        r.b = r.form == 3 ? static_cast<int>(rng() % h) : static_cast<int>(rng() % (h + 1));
        rules.push_back(r);
      }
    }
    std::vector<Pairs> rel(inputs + derived);
    std::string text;
    for (int i = 0; i < inputs + derived; ++i) {
      text += ".decl r" + std::to_string(i) + "(x: number, y: number)\n";
    }
    std::string facts[inputs];
    for (int i = 0; i < inputs; ++i) {
      for (int k = 0; k < 12; ++k) {
        int x = static_cast<int>(rng() % 6), y = static_cast<int>(rng() % 6);
        rel[i].insert({x, y});
        facts[i] += std::to_string(x) + "\t" + std::to_string(y) + "\n";
      }
    }
    for (const RandomRule& r : rules) {
      std::string h = "r" + std::to_string(r.head), a = "r" + std::to_string(r.a),
                  b = "r" + std::to_string(r.b);
      switch (r.form) {
        case 0:
          text += h + "(x, y) :- " + a + "(x, y).\n";
          break;
        case 1:
          text += h + "(x, y) :- " + a + "(y, x).\n";
          break;
        case 2:
          text += h + "(x, y) :- " + a + "(x, w), " + b + "(w, y).\n";
          break;
        case 3:
          text += h + "(x, y) :- " + a + "(x, y), !" + b + "(x, y).\n";
          break;
      }
    }
    // Naive: relation by relation (negation only looks lower), to a fixpoint.
    for (int h = inputs; h < inputs + derived; ++h) {
      for (bool changed = true; changed;) {
        changed = false;
        for (const RandomRule& r : rules) {
          if (r.head != h) continue;
          for (auto p : Apply(r, rel)) changed |= rel[h].insert(p).second;
        }
      }
    }
    Harness harness(text);
    for (int i = 0; i < inputs; ++i) harness.Facts("r" + std::to_string(i), facts[i]);
    harness.Run();
    for (int i = inputs; i < inputs + derived; ++i) {
      Rows want;
      for (auto [x, y] : rel[i]) want.insert(std::to_string(x) + "," + std::to_string(y));
      EXPECT_EQ(harness.Rows("r" + std::to_string(i)), want) << "trial " << trial << "\n" << text;
    }
  }
}

// Non-linear closure derives each path many times over (both atoms read
// the recursive relation, one of them its delta): the paths must be exactly
// the linear closure's, on a chain (one long path) and on a seeded random
// graph with cycles.
TEST(EngineTest, NonLinearClosureEqualsLinearOnChainAndRandomGraph) {
  std::string chain, random;
  for (int i = 0; i < 80; ++i) chain += std::to_string(i) + "\t" + std::to_string(i + 1) + "\n";
  std::mt19937 rng(11);
  for (int i = 0; i < 240; ++i) {
    random += std::to_string(rng() % 90) + "\t" + std::to_string(rng() % 90) + "\n";
  }
  for (const std::string& edges : {chain, random}) {
    Rows paths[2];
    for (int linear = 0; linear < 2; ++linear) {
      Harness h(std::string(".decl edge(x: number, y: number)\n.decl path(x: number, y: number)\n"
                            "path(x, y) :- edge(x, y).\n") +
                (linear ? "path(x, z) :- path(x, y), edge(y, z).\n"
                        : "path(x, z) :- path(x, y), path(y, z).\n"));
      h.Facts("edge", edges);
      h.Run();
      paths[linear] = h.Rows("path");
    }
    EXPECT_EQ(paths[0], paths[1]);
    EXPECT_GT(paths[0].size(), 3000u);
  }
}

// A body atom repeated as written (same relation, variables and constants)
// is one premise (plan.h): the same rows in the same order as the body
// without the copies, in recursion, next to negation and inside aggregates;
// with provenance every copy names the row its first copy matched.
TEST(EngineTest, RepeatedBodyAtomsActAsOne) {
  const std::string decls =
      ".decl edge(x: number, y: number)\n.decl path(x: number, y: number)\n"
      ".decl n(x: number, c: number)\n.decl q(y: number)\n.decl s(x: number)\n"
      ".decl w(x: number)\n";
  const std::string once =
      "path(x, y) :- edge(x, y).\npath(x, z) :- path(x, y), path(y, z).\n"
      "n(x, c) :- edge(x, _), c = count : { path(x, y) }.\nq(y) :- edge(1, y).\n"
      "s(x) :- path(x, y), !edge(x, x), x < y.\nw(x) :- edge(x, _), edge(_, x).\n";
  const std::string copies =
      "path(x, y) :- edge(x, y), edge(x, y).\n"
      "path(x, z) :- path(x, y), path(y, z), path(x, y), path(y, z).\n"
      "n(x, c) :- edge(x, _), c = count : { path(x, y), path(x, y) }.\n"
      "q(y) :- edge(1, y), edge(1, y).\n"
      "s(x) :- path(x, y), !edge(x, x), path(x, y), x < y, path(x, y).\n"
      "w(x) :- edge(x, _), edge(_, x), edge(x, _).\n";
  const std::string edges = "1\t2\n2\t3\n3\t1\n3\t4\n4\t5\n5\t5\n6\t1\n";
  EngineOptions options;
  options.provenance = true;
  std::string out[2];
  for (int with_copies = 0; with_copies < 2; ++with_copies) {
    Harness h(decls + (with_copies ? copies : once), options);
    h.Facts("edge", edges);
    h.Run();
    for (const char* relation : {"path", "n", "q", "s", "w"}) {
      out[with_copies] += std::string(relation) + ":\n";
      FormatFacts(*h.db().Find(relation), h.db().symbols(), out[with_copies]);
    }
    if (!with_copies) continue;
    // path(x, z) :- path(x, y), path(y, z), path(x, y), path(y, z).
    ProofPrinter printer(h.program(), h.db(), h.engine().relations(), h.engine().provenance());
    const int path = h.program().RelationId("path");
    size_t checked = 0;
    for (uint32_t row = 0; row < h.db().Find("path")->size(); ++row) {
      nlohmann::json json = printer.Json(path, row, 2);
      if (json["premises"].size() != 4) continue;
      EXPECT_EQ(json["premises"][0], json["premises"][2]);
      EXPECT_EQ(json["premises"][1], json["premises"][3]);
      ++checked;
    }
    EXPECT_GT(checked, 0u);
  }
  EXPECT_EQ(out[0], out[1]);
}

TEST(EngineTest, OutputOrderIsDeterministic) {
  auto run = [] {
    Harness h(
        ".decl e(x: number, y: number)\n.decl p(x: number, y: number)\n"
        "p(x, y) :- e(x, y).\np(x, z) :- p(x, y), e(y, z).\n");
    h.Facts("e", "3\t1\n1\t2\n2\t3\n5\t4\n");
    h.Run();
    std::string out;
    FormatFacts(*h.db().Find("p"), h.db().symbols(), out);
    return out;
  };
  EXPECT_EQ(run(), run());
}

TEST(EngineTest, IndexesAreBuiltForBoundColumns) {
  Harness h(
      ".decl e(x: number, y: number)\n.decl p(x: number, y: number)\n"
      "p(x, y) :- e(x, y).\np(x, z) :- p(x, y), e(y, z).\n");
  h.Facts("e", "1\t2\n2\t3\n");
  h.Run();
  EXPECT_TRUE(h.db().Find("e")->HasIndex(0b01));  // e(y, _) with y bound
  // The version with the delta on e (p looked up by its second column) can
  // only fire in the first iteration, when p is still empty: never built.
  EXPECT_FALSE(h.db().Find("p")->HasIndex(0b10));
}

}  // namespace
}  // namespace semloc::rules

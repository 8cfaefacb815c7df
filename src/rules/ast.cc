#include "rules/ast.h"

#include <algorithm>
#include <charconv>

namespace semloc::rules {
namespace {

std::string Quote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += c;
    }
  }
  return out + "\"";
}

std::string FloatText(double v) {
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  std::string out(buffer, ec == std::errc() ? ptr : buffer);
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}

std::string Join(const std::vector<ExprPtr>& args) {
  std::string out;
  for (size_t i = 0; i < args.size(); ++i) {
    if (i) out += ", ";
    out += ToString(*args[i]);
  }
  return out;
}

}  // namespace

std::string_view AggregateOpName(AggregateOp op) {
  switch (op) {
    case AggregateOp::kCount:
      return "count";
    case AggregateOp::kSum:
      return "sum";
    case AggregateOp::kMin:
      return "min";
    case AggregateOp::kMax:
      return "max";
    case AggregateOp::kMean:
      return "mean";
  }
  return "?";
}

std::string ToString(const Expr& e) {
  switch (e.kind) {
    case Expr::Kind::kVariable:
    case Expr::Kind::kWildcard:
      return e.name;
    case Expr::Kind::kNumber:
      return e.unsigned_literal ? std::to_string(static_cast<uint64_t>(e.number))
                                : std::to_string(e.number);
    case Expr::Kind::kFloat:
      return FloatText(e.real);
    case Expr::Kind::kString:
      return Quote(e.name);
    case Expr::Kind::kUnary:
      return UnaryPrefix(e) + ToString(*e.args[0]);
    case Expr::Kind::kBinary:
      return "(" + ToString(*e.args[0]) + " " + e.name + " " + ToString(*e.args[1]) + ")";
    case Expr::Kind::kFunctor:
      return e.name + "(" + Join(e.args) + ")";
    case Expr::Kind::kUserFunctor:
      return "@" + e.name + "(" + Join(e.args) + ")";
    case Expr::Kind::kCast:
      return "as(" + ToString(*e.args[0]) + ", " + e.name + ")";
    case Expr::Kind::kAggregate: {
      std::string out(AggregateOpName(e.aggregate_op));
      if (!e.args.empty()) out += " " + ToString(*e.args[0]);
      out += " : { ";
      for (size_t i = 0; i < e.aggregate_body.size(); ++i) {
        const Literal& l = e.aggregate_body[i];
        if (i) out += ", ";
        out += ToString(l);
      }
      return out + " }";
    }
  }
  return "?";
}

std::string ToString(const Atom& atom) { return atom.relation + "(" + Join(atom.args) + ")"; }

const Expr* FindFunctorCall(const Expr& e, std::string_view name) {
  if (e.kind == Expr::Kind::kFunctor && e.name == name) return &e;
  for (const ExprPtr& a : e.args)
    if (const Expr* found = FindFunctorCall(*a, name)) return found;
  for (const Literal& l : e.aggregate_body) {
    const Expr* found = nullptr;
    ForEachTopExpression(l, [&](const Expr& x) {
      if (found == nullptr) found = FindFunctorCall(x, name);
    });
    if (found) return found;
  }
  return nullptr;
}

bool IsWordOperator(std::string_view word) {
  static constexpr std::string_view kWords[] = {"band", "bor", "bxor", "bshl", "bshr", "bshru",
                                                "land", "lor", "lxor", "bnot", "lnot"};
  return std::find(std::begin(kWords), std::end(kWords), word) != std::end(kWords);
}

std::string_view TextConstraintName(std::string_view op) {
  if (op.starts_with('!')) op.remove_prefix(1);
  return op == "match" || op == "contains" ? op : std::string_view();
}

std::string ComparisonText(const std::string& op, const std::string& lhs, const std::string& rhs) {
  if (IsTextConstraint(op)) return op + "(" + lhs + ", " + rhs + ")";
  return lhs + " " + op + " " + rhs;
}

std::string ToString(const Literal& l) {
  switch (l.kind) {
    case Literal::Kind::kAtom:
      return ToString(l.atom);
    case Literal::Kind::kNegatedAtom:
      return "!" + ToString(l.atom);
    case Literal::Kind::kComparison:
      return ComparisonText(l.op, ToString(*l.lhs), ToString(*l.rhs));
  }
  return "?";
}

}  // namespace semloc::rules

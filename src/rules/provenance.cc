#include "rules/provenance.h"

#include <algorithm>

namespace semloc::rules {

void Provenance::Record(uint32_t relation, uint32_t row, int32_t clause,
                        std::span<const PremiseRef> premises) {
  if (records_[relation].entries.size() > row) Truncate(relation, row);
  PerRelation& r = records_[relation];
  // Rows inserted without a record (input facts) get explicit input entries.
  while (r.entries.size() < row) {
    r.entries.push_back({kInputFact, static_cast<uint32_t>(r.premises.size())});
  }
  r.entries.push_back({clause, static_cast<uint32_t>(r.premises.size())});
  r.premises.insert(r.premises.end(), premises.begin(), premises.end());
}

Provenance::Derivation Provenance::Get(uint32_t relation, uint32_t row) const {
  if (relation >= records_.size()) return {};
  const PerRelation& r = records_[relation];
  if (row >= r.entries.size()) return {};
  uint32_t begin = r.entries[row].premise_begin;
  uint32_t end = row + 1 < r.entries.size() ? r.entries[row + 1].premise_begin
                                            : static_cast<uint32_t>(r.premises.size());
  return {r.entries[row].clause,
          std::span<const PremiseRef>(r.premises.data() + begin, end - begin)};
}

void Provenance::Truncate(uint32_t relation, size_t rows) {
  if (relation >= records_.size()) return;
  PerRelation& r = records_[relation];
  if (rows >= r.entries.size()) return;
  r.premises.resize(r.entries[rows].premise_begin);
  r.entries.resize(rows);
}

size_t Provenance::Bytes() const {
  size_t n = 0;
  for (const PerRelation& r : records_) {
    n += r.entries.capacity() * sizeof(Entry) + r.premises.capacity() * sizeof(PremiseRef);
  }
  return n;
}

std::string ProofPrinter::TupleText(uint32_t relation, uint32_t row) const {
  const kb::Relation& rel = *relations_[relation];
  std::span<const kb::Word> t = rel.Row(row);
  std::string out = rel.name() + "(";
  for (size_t i = 0; i < t.size(); ++i) {
    if (i) out += ", ";
    std::string cell = db_.Format(t[i], rel.types()[i]);
    out += rel.types()[i] == kb::ColumnType::kSymbol ? "\"" + cell + "\"" : cell;
  }
  return out + ")";
}

ProofPrinter::Walk ProofPrinter::Start(int max_depth) {
  int depth = std::max(1, max_depth);
  return {std::min(depth, kMaxDepth), depth > kMaxDepth};
}

// Why premises were left out, when it is not just the caller's max_depth.
std::string ProofPrinter::CutNote(const Walk& walk, bool by_depth) {
  if (!by_depth) return "proof cut after " + std::to_string(kMaxSteps) + " tuples";
  if (walk.clamped) {
    return "proof cut at " + std::to_string(kMaxDepth) + " levels, the most a proof prints";
  }
  return "";
}

void ProofPrinter::TextRec(uint32_t relation, uint32_t row, int depth, Walk& walk,
                           std::string& out) const {
  ++walk.steps;
  std::string indent(static_cast<size_t>(depth) * 2, ' ');
  Provenance::Derivation d = provenance_.Get(relation, row);
  out += indent + TupleText(relation, row);
  if (d.clause == Provenance::kInputFact) {
    out += "  [input fact]\n";
    return;
  }
  const Clause& c = program_.program.clauses[d.clause];
  out += "  [rule " + c.location.ToString() + ": " + c.text + "]\n";
  bool by_depth = depth + 1 >= walk.max_depth;
  if (by_depth || walk.steps >= kMaxSteps) {
    if (!d.premises.empty()) {
      std::string note = CutNote(walk, by_depth);
      out += indent + "  ..." + (note.empty() ? "" : " (" + note + ")") + "\n";
    }
    return;
  }
  for (size_t i = 0; i < d.premises.size(); ++i) {
    if (walk.steps >= kMaxSteps) {
      out += indent + "  ... (" + CutNote(walk, false) + ")\n";
      return;
    }
    TextRec(d.premises[i].relation, d.premises[i].row, depth + 1, walk, out);
  }
}

std::string ProofPrinter::Text(uint32_t relation, uint32_t row, int max_depth) const {
  std::string out;
  Walk walk = Start(max_depth);
  TextRec(relation, row, 0, walk, out);
  return out;
}

nlohmann::json ProofPrinter::Json(uint32_t relation, uint32_t row, int max_depth) const {
  Walk walk = Start(max_depth);
  return JsonRec(relation, row, 0, walk);
}

nlohmann::json ProofPrinter::JsonRec(uint32_t relation, uint32_t row, int depth, Walk& walk) const {
  ++walk.steps;
  nlohmann::json node;
  node["tuple"] = TupleText(relation, row);
  node["relation"] = relations_[relation]->name();
  Provenance::Derivation d = provenance_.Get(relation, row);
  if (d.clause == Provenance::kInputFact) {
    node["input"] = true;
    return node;
  }
  const Clause& c = program_.program.clauses[d.clause];
  node["rule"] = c.text;
  node["location"] = c.location.ToString();
  nlohmann::json premises = nlohmann::json::array();
  bool by_depth = depth + 1 >= walk.max_depth;
  for (size_t i = 0; i < d.premises.size(); ++i) {
    if (by_depth || walk.steps >= kMaxSteps) {
      node["truncated"] = true;
      std::string note = CutNote(walk, by_depth);
      if (!note.empty()) node["note"] = note;
      break;
    }
    premises.push_back(JsonRec(d.premises[i].relation, d.premises[i].row, depth + 1, walk));
  }
  node["premises"] = std::move(premises);
  return node;
}

}  // namespace semloc::rules

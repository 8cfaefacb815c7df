#include "service/shared_knowledge_base.h"

#include "common/error.h"
#include "kb/value.h"

namespace semloc::service {

using nlohmann::json;

SharedKnowledgeBase::SharedKnowledgeBase(std::string path, int readers) : path_(std::move(path)) {
  if (readers < 1) ThrowInput("query readers must be at least 1");
  writer_ = rules::KnowledgeBase::Open(path_, false);
  // Stored rules that no longer analyse (edited in the file, or against
  // facts of another shape) would fail every query with 400: refuse to start
  // instead, with their file:line:col (Error(kInput)).
  writer_->DerivedRelations();
  readers_.resize(static_cast<size_t>(readers));
  for (Reader& r : readers_) r.kb = rules::KnowledgeBase::Open(path_, true);
  CountFacts();
}

SharedKnowledgeBase::~SharedKnowledgeBase() = default;

void SharedKnowledgeBase::CountFacts() {
  const kb::Database& db = writer_->facts();
  size_t n = 0;
  for (const std::string& name : db.RelationNames()) n += db.Find(name)->size();
  facts_ = n;
}

void SharedKnowledgeBase::NoticeOtherWriters() {
  // A write under way checks for itself (Write) and bumps the generation if
  // it changes anything; a query does not queue behind it, which may wait
  // for another process's lock.
  std::unique_lock write(write_mu_, std::try_to_lock);
  if (!write.owns_lock()) return;
  try {
    ReloadWriter(/*wait=*/false);
  } catch (const BusyError&) {
    // Another process holds the file locked (it is writing): answer at once
    // from what was last read, and look again at the next request.
  }
}

void SharedKnowledgeBase::ReloadWriter(bool wait) {
  if (writer_->ReloadIfChangedElsewhere(wait)) {
    generation_++;
    CountFacts();
  }
}

SharedKnowledgeBase::Reader& SharedKnowledgeBase::Acquire() {
  NoticeOtherWriters();
  Reader* reader = nullptr;
  {
    std::unique_lock lock(pool_mu_);
    pool_cv_.wait(lock, [&] {
      for (Reader& r : readers_)
        if (!r.busy) return true;
      return false;
    });
    for (Reader& r : readers_) {
      if (!r.busy) {
        reader = &r;
        break;
      }
    }
    reader->busy = true;
  }
  try {
    // A current copy answers without the file lock, so a query does not wait
    // for a write under way (which may itself wait for another process); the
    // write's generation is bumped before it is acknowledged.
    if (reader->generation != generation_.load()) {
      std::shared_lock file(file_mu_);
      const uint64_t now = generation_.load();
      reader->kb.reset();
      reader->kb = rules::KnowledgeBase::Open(path_, true);
      reader->generation = now;
    }
  } catch (...) {
    Release(*reader);
    throw;
  }
  return *reader;
}

void SharedKnowledgeBase::Release(Reader& reader) {
  {
    std::lock_guard lock(pool_mu_);
    reader.busy = false;
  }
  pool_cv_.notify_one();
}

namespace {

// Releases a reader at scope exit, also when the engine throws.
template <typename F>
struct OnExit {
  F f;
  ~OnExit() { f(); }
};
template <typename F>
OnExit(F) -> OnExit<F>;

}  // namespace

json SharedKnowledgeBase::Query(std::string_view query, const rules::EngineOptions& options,
                                size_t max_rows) {
  Reader& reader = Acquire();
  OnExit release{[&] { Release(reader); }};
  rules::QueryResult result = reader.kb->Query(query, options);
  const kb::SymbolTable& symbols = reader.kb->facts().symbols();
  json types = json::array();
  for (kb::ColumnType t : result.types) types.push_back(std::string(kb::ColumnTypeName(t)));
  json rows = json::array();
  for (size_t i = 0; i < result.rows.size() && i < max_rows; ++i) {
    json row = json::array();
    const auto& words = result.rows[i];
    for (size_t c = 0; c < words.size(); ++c) {
      switch (result.types[c]) {
        case kb::ColumnType::kSymbol:
          row.push_back(std::string(result.SymbolText(symbols, words[c])));
          break;
        case kb::ColumnType::kNumber:
          row.push_back(kb::ToNumber(words[c]));
          break;
        case kb::ColumnType::kUnsigned:
          row.push_back(kb::ToUnsigned(words[c]));
          break;
        case kb::ColumnType::kFloat:
          row.push_back(kb::ToFloat(words[c]));
          break;
      }
    }
    rows.push_back(std::move(row));
  }
  json out = {{"columns", result.columns},
              {"types", std::move(types)},
              {"rows", std::move(rows)},
              {"count", result.rows.size()},
              {"truncated", result.rows.size() > max_rows}};
  if (result.columns.empty()) out["holds"] = !result.rows.empty();
  return out;
}

json SharedKnowledgeBase::Explain(std::string_view goal, int depth, size_t limit,
                                  const rules::EngineOptions& options) {
  Reader& reader = Acquire();
  OnExit release{[&] { Release(reader); }};
  std::string text = reader.kb->Explain(goal, depth, limit, true, options);
  json proofs = json::parse(text, nullptr, false);
  if (proofs.is_discarded()) ThrowRuntime("the knowledge base's explanation is not valid JSON");
  return proofs;
}

size_t SharedKnowledgeBase::Assert(std::string_view jsonl) {
  return Write([&](rules::KnowledgeBase& kb) { return kb.Assert(jsonl, "<request>"); });
}

size_t SharedKnowledgeBase::Retract(std::string_view jsonl) {
  return Write([&](rules::KnowledgeBase& kb) { return kb.Retract(jsonl, "<request>"); });
}

size_t SharedKnowledgeBase::Write(const std::function<size_t(rules::KnowledgeBase&)>& change) {
  std::lock_guard write(write_mu_);
  std::unique_lock file(file_mu_);
  // Another process's commit first: the change applies to the file as it is
  // (and the facts gauge follows it also when `change` then fails).
  ReloadWriter(/*wait=*/true);
  size_t changed = change(*writer_);
  if (changed > 0) generation_++;
  CountFacts();
  return changed;
}

}  // namespace semloc::service

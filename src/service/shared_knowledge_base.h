// SharedKnowledgeBase: one KB file (rules/knowledge_base.h) shared by the
// service's threads. rules::KnowledgeBase is not thread-safe, so:
//  - writes (Assert, Retract) go through one read-write KnowledgeBase, one
//    at a time, each one SQLite transaction (all or nothing);
//  - queries and explanations run on a pool of read-only KnowledgeBases,
//    one request per copy at a time, so up to `readers` run in parallel.
//    A write bumps a generation number; a copy older than the last write is
//    reopened from the file before it answers, so a client that wrote and
//    then asks sees its write.
// Reopening happens under a shared lock that writes take exclusively, so a
// copy never reads the file in the middle of a write.
// Another process may write to the file too (`semloc kb load` while the
// service runs): before each request the writer's copy asks SQLite whether
// anyone else committed (PRAGMA data_version, one cheap query); if so it is
// re-read and the generation bumped, so the request sees that write.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <vector>

#include "rules/engine.h"
#include "rules/knowledge_base.h"

namespace semloc::service {

class SharedKnowledgeBase {
 public:
  // Opens the file (Error(kInput) when it is not a KB) and `readers` copies.
  SharedKnowledgeBase(std::string path, int readers);
  ~SharedKnowledgeBase();

  // {"columns": [...], "types": [...], "rows": [[...]], "count": n,
  //  "truncated": bool} (+ "holds" for a query without variables); symbols
  // as strings, numbers as integers, floats as numbers. At most `max_rows`
  // rows (count is the full number). Error(kInput) / Error(kLimit) from the
  // engine pass through.
  nlohmann::json Query(std::string_view query, const rules::EngineOptions& options,
                       size_t max_rows);
  // Proof trees of up to `limit` tuples matching `goal`, as JSON.
  nlohmann::json Explain(std::string_view goal, int depth, size_t limit,
                         const rules::EngineOptions& options);

  // All-or-nothing writes of JSON-lines facts; return facts added / removed.
  size_t Assert(std::string_view jsonl);
  size_t Retract(std::string_view jsonl);

  // Number of stored facts after the last write.
  size_t facts() const { return facts_.load(); }
  uint64_t writes() const { return generation_.load(); }
  const std::string& path() const { return path_; }

 private:
  struct Reader {
    std::unique_ptr<rules::KnowledgeBase> kb;
    uint64_t generation = 0;
    bool busy = false;
  };
  // A free reader, current with the last write (blocks while all are busy).
  Reader& Acquire();
  void Release(Reader& reader);
  void CountFacts();
  // Re-reads the writer's copy and bumps the generation when another
  // connection committed to the file (see the header comment).
  void NoticeOtherWriters();
  // Under write_mu_: re-reads the writer's copy if another connection
  // committed, bumping the generation and recounting the facts.
  void ReloadWriter(bool wait);
  // Runs one write (Assert or Retract) under the writer and file locks; bumps the
  // generation when it changed anything. Returns what `change` returns.
  size_t Write(const std::function<size_t(rules::KnowledgeBase&)>& change);

  std::string path_;
  std::mutex write_mu_;        // one writer at a time
  std::shared_mutex file_mu_;  // exclusive: a write; shared: a reader reopening
  std::unique_ptr<rules::KnowledgeBase> writer_;
  std::mutex pool_mu_;
  std::condition_variable pool_cv_;
  std::vector<Reader> readers_;
  std::atomic<uint64_t> generation_{0};
  std::atomic<size_t> facts_{0};
};

}  // namespace semloc::service

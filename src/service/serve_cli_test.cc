// `semloc serve` as a process: options, the banner and warnings, SIGTERM,
// and kill -9 in the middle of a stream of writes (the quick version of
// tools/service/crash_test.sh).
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <future>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "rules/knowledge_base.h"
#include "service/service_test_support.h"
#include "support/process.h"

namespace semloc::service {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::SourcePath;
using semloc::testing::WriteFile;
using testing::MakeTestKb;
using testing::ServeProcess;

class ServeCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc-serve-cli");
    kb_ = dir_ + "/kb.sqlite";
    MakeTestKb(kb_, 10);
    token_file_ = dir_ + "/token";
    WriteFile(token_file_, "t0ken\n");
  }
  std::vector<std::string> Args(const std::string& listen = "127.0.0.1:0") {
    return {"--kb",
            kb_,
            "--map",
            SourcePath("data/maps/mrclam.json"),
            "--listen",
            listen,
            "--token-file",
            token_file_,
            "--particles",
            "200",
            "--no-filter",
            "--query-timeout",
            "1"};
  }
  std::string dir_, kb_, token_file_;
};

TEST_F(ServeCliTest, HelpAndBadOptions) {
  auto help = RunSemloc({"serve", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--token-file"), std::string::npos);
  EXPECT_NE(help.out.find("--allow-unauthenticated"), std::string::npos);
  auto listen = RunSemloc({"serve", "--kb", kb_, "--map", SourcePath("data/maps/mrclam.json"),
                           "--listen", "localhost:http"});
  EXPECT_EQ(listen.exit_code, 2);
  EXPECT_NE(listen.err.find("--listen port"), std::string::npos) << listen.err;
  auto both = RunSemloc({"serve", "--kb", kb_, "--map", SourcePath("data/maps/mrclam.json"),
                         "--token-file", token_file_, "--allow-unauthenticated"});
  EXPECT_EQ(both.exit_code, 2);
  auto keep_alive = RunSemloc({"serve", "--kb", kb_, "--map", SourcePath("data/maps/mrclam.json"),
                               "--listen", "127.0.0.1:0", "--keep-alive-timeout", "0"});
  EXPECT_EQ(keep_alive.exit_code, 2);
  EXPECT_NE(keep_alive.err.find("--keep-alive-timeout"), std::string::npos) << keep_alive.err;
  auto missing = RunSemloc({"serve", "--kb", dir_ + "/none.sqlite", "--map",
                            SourcePath("data/maps/mrclam.json"), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.sqlite"), std::string::npos) << missing.err;
}

// Every numeric option is checked as the command line is read (exit 2
// naming the option), before the map or the KB is opened: --keep-alive-timeout
// and --particles used to be checked only after the map was loaded, so a
// missing map hid them.
TEST_F(ServeCliTest, BadNumbersAreRefusedBeforeAnyFileIsRead) {
  const std::vector<std::pair<std::string, std::string>> bad = {{"--keep-alive-timeout", "0"},
                                                                {"--keep-alive-timeout", "-5"},
                                                                {"--keep-alive-timeout", "3601"},
                                                                {"--keep-alive-timeout", "1.5"},
                                                                {"--particles", "0"},
                                                                {"--particles", "-1"},
                                                                {"--threads", "0"},
                                                                {"--threads", "1"},
                                                                {"--max-body", "0"},
                                                                {"--max-body", "15"},
                                                                {"--query-readers", "0"},
                                                                {"--query-timeout", "0"},
                                                                {"--query-timeout", "nan"},
                                                                {"--max-tuples", "0"},
                                                                {"--seed", "-1"}};
  for (const auto& [option, value] : bad) {
    auto r = RunSemloc({"serve", "--kb", dir_ + "/none.sqlite", "--map", dir_ + "/none.json",
                        "--listen", "127.0.0.1:0", option, value});
    EXPECT_EQ(r.exit_code, 2) << option << " " << value << ": " << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << option << " " << value << ": " << r.err;
    EXPECT_EQ(r.err.find("none.json"), std::string::npos)
        << option << " " << value << ": " << r.err;
  }
}

TEST_F(ServeCliTest, SigtermFinishesInFlightAndKeepsCommittedWrites) {
  ServeProcess server(Args());
  ASSERT_GT(server.port(), 0) << server.Stderr();
  httplib::Client c("127.0.0.1", server.port());
  httplib::Headers auth = {{"Authorization", "Bearer t0ken"}};
  auto w = c.Post("/facts", auth, R"j({"facts": [{"relation": "edge", "args": ["s", "t"]}]})j",
                  "application/json");
  ASSERT_TRUE(w);
  ASSERT_EQ(w->status, 200) << w->body;
  // A request in flight when the signal comes is still answered.
  auto slow = std::async(std::launch::async, [&] {
    httplib::Client s("127.0.0.1", server.port());
    s.set_read_timeout(20, 0);
    auto r = s.Post("/query",
                    R"j({"q": "n(A), n(B), n(C), n(D), n(E), n(F), n(G), n(H), n(I), )j"
                    R"j(A + B + C + D + E + F + G + H + I < 0"})j",
                    "application/json");
    return r ? r->status : -1;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  server.Signal(SIGTERM);
  int status = slow.get();
  EXPECT_TRUE(status == 200 || status == 422) << status;
  EXPECT_EQ(server.Wait(), 0) << server.Stderr();
  EXPECT_NE(server.Stderr().find("SIGTERM"), std::string::npos);
  auto kb = rules::KnowledgeBase::Open(kb_, true);
  EXPECT_EQ(kb->Query("edge(s, t)").rows.size(), 1u);
}

TEST_F(ServeCliTest, WarnsWhenNotOnLoopbackOrWithoutToken) {
  ServeProcess open({"--kb", kb_, "--map", SourcePath("data/maps/mrclam.json"), "--listen",
                     "0.0.0.0:0", "--particles", "200", "--no-filter"});
  ASSERT_GT(open.port(), 0) << open.Stderr();
  EXPECT_NE(open.Stderr().find("warning: listening on 0.0.0.0"), std::string::npos);
  EXPECT_NE(open.Stderr().find("are refused"), std::string::npos);
  open.Signal(SIGTERM);
  EXPECT_EQ(open.Wait(), 0);
}

std::string IntegrityCheck(const std::string& path) {
  sqlite3* db = nullptr;
  std::string result;
  // Read-write, as a restarted server opens it: SQLite rolls back the hot
  // journal a killed writer leaves.
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr) == SQLITE_OK) {
      while (sqlite3_step(st) == SQLITE_ROW)
        result += reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return result;
}

// kill -9 during a stream of POST /facts from two clients: the file passes
// PRAGMA integrity_check and holds every fact that was answered 2xx.
TEST_F(ServeCliTest, KillNineDuringWritesLosesNothingAcknowledged) {
  ServeProcess server(Args());
  ASSERT_GT(server.port(), 0) << server.Stderr();
  std::atomic<bool> stop{false};
  auto writer = [&](int id) {
    std::vector<int> acked;
    httplib::Client c("127.0.0.1", server.port());
    httplib::Headers auth = {{"Authorization", "Bearer t0ken"}};
    for (int i = 0; !stop.load(); ++i) {
      std::string node = "w" + std::to_string(id) + "_" + std::to_string(i);
      auto r = c.Post(
          "/facts", auth,
          nlohmann::json{{"facts", {{{"relation", "edge"}, {"args", {node, "sink"}}}}}}.dump(),
          "application/json");
      if (!r) break;  // the server is gone
      if (r->status / 100 == 2) acked.push_back(i);
    }
    return acked;
  };
  auto a = std::async(std::launch::async, writer, 0);
  auto b = std::async(std::launch::async, writer, 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  server.Signal(SIGKILL);
  EXPECT_EQ(server.Wait(), -SIGKILL);
  stop = true;
  std::vector<int> acked[2] = {a.get(), b.get()};
  ASSERT_GT(acked[0].size() + acked[1].size(), 0u);
  EXPECT_EQ(IntegrityCheck(kb_), "ok");
  auto kb = rules::KnowledgeBase::Open(kb_, false);
  for (int id = 0; id < 2; ++id) {
    for (int i : acked[id]) {
      std::string q = "edge(w" + std::to_string(id) + "_" + std::to_string(i) + ", sink)";
      EXPECT_EQ(kb->Query(q).rows.size(), 1u) << q;
    }
  }
}

}  // namespace
}  // namespace semloc::service

#include "service/service_test_support.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "kb/database.h"
#include "kb/sqlite_store.h"
#include "rules/knowledge_base.h"
#include "support/process.h"

namespace semloc::service::testing {

void MakeTestKb(const std::string& path, int n_count) {
  {
    kb::Database db;
    kb::SqliteStore store = kb::SqliteStore::Create(path, true);
    store.Save(db);
  }
  auto kb = rules::KnowledgeBase::Open(path);
  kb->AddRules("closure.dl",
               ".decl edge(a: symbol, b: symbol)\n"
               ".decl n(v: number)\n"
               ".decl path(a: symbol, b: symbol)\n"
               "path(X, Y) :- edge(X, Y).\n"
               "path(X, Z) :- path(X, Y), edge(Y, Z).\n");
  std::string facts =
      "{\"relation\": \"edge\", \"args\": [\"a\", \"b\"]}\n"
      "{\"relation\": \"edge\", \"args\": [\"b\", \"c\"]}\n";
  for (int i = 0; i < n_count; ++i)
    facts += "{\"relation\": \"n\", \"args\": [" + std::to_string(i) + "]}\n";
  kb->Assert(facts, "test");
}

ServerOptions TestOptions(const std::string& kb_path) {
  ServerOptions o;
  o.kb_path = kb_path;
  o.map_path = semloc::testing::SourcePath("data/maps/mrclam.json");
  o.host = "127.0.0.1";
  o.port = 0;
  o.token = "s3cret";
  o.threads = 8;
  o.localizer.filter.particles = 300;
  o.localizer.filter.min_particles = 100;
  o.localizer.filter.max_particles = 300;
  return o;
}

InProcessServer::InProcessServer(ServerOptions options)
    : server_(std::make_unique<Server>(std::move(options))) {
  port_ = server_->Bind();
  thread_ = std::thread([this] { server_->Run(); });
}

InProcessServer::~InProcessServer() { Stop(); }

void InProcessServer::Stop() {
  if (!thread_.joinable()) return;
  server_->Stop();
  thread_.join();
}

ServeProcess::ServeProcess(const std::vector<std::string>& args) {
  err_path_ = semloc::testing::MakeTempDir("semloc-serve") + "/stderr.txt";
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    FILE* err = std::fopen(err_path_.c_str(), "w");
    if (err) dup2(fileno(err), 2);
    FILE* null = std::fopen("/dev/null", "w");
    if (null) dup2(fileno(null), 1);
    std::vector<char*> argv;
    std::string program = SEMLOC_BINARY;
    std::string serve = "serve";
    argv.push_back(program.data());
    argv.push_back(serve.data());
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  static const std::regex kBanner(R"(listening on http://[^\s:]+:(\d+))");
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    std::smatch m;
    std::string err = Stderr();
    if (std::regex_search(err, m, kBanner)) {
      port_ = std::stoi(m[1].str());
      return;
    }
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      waited_ = true;
      status_ = status;
      return;
    }
    usleep(20'000);
  }
}

ServeProcess::~ServeProcess() {
  if (!waited_ && pid_ > 0) {
    kill(pid_, SIGKILL);
    Wait();
  }
}

void ServeProcess::Signal(int sig) {
  if (!waited_) kill(pid_, sig);
}

int ServeProcess::Wait() {
  if (!waited_) {
    waitpid(pid_, &status_, 0);
    waited_ = true;
  }
  if (WIFEXITED(status_)) return WEXITSTATUS(status_);
  if (WIFSIGNALED(status_)) return -WTERMSIG(status_);
  return -1000;
}

std::string ServeProcess::Stderr() const {
  std::ifstream in(err_path_, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

}  // namespace semloc::service::testing

// Test support for the service: a knowledge-base file with a small rule
// program, a Server run in-process on a free loopback port, and a
// `semloc serve` child process whose port is read from its banner.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "service/server.h"

namespace semloc::service::testing {

// A KB at `path`: rules path(X, Y) (transitive closure of edge), facts
// edge(a, b), edge(b, c) and n(0) .. n(n_count - 1) (numbers, for slow
// queries).
void MakeTestKb(const std::string& path, int n_count = 100);

// Options for a loopback server on any free port over the test KB and the
// MRCLAM map, with a small particle count so that frames are fast.
ServerOptions TestOptions(const std::string& kb_path);

// Runs a Server on its own thread; stops and joins on destruction.
class InProcessServer {
 public:
  explicit InProcessServer(ServerOptions options);
  ~InProcessServer();
  int port() const { return port_; }
  void Stop();

 private:
  std::unique_ptr<Server> server_;
  std::thread thread_;
  int port_ = 0;
};

// `semloc serve ARGS` as a child process (its stderr goes to a file).
class ServeProcess {
 public:
  // Starts the binary and waits (up to 20 s) for "listening on
  // http://HOST:PORT"; port() is 0 when it exited or did not say so.
  explicit ServeProcess(const std::vector<std::string>& args);
  ~ServeProcess();  // SIGKILL if still running
  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  void Signal(int sig);
  // Waits for the exit; returns the exit code (-signal when killed).
  int Wait();
  std::string Stderr() const;

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string err_path_;
  bool waited_ = false;
  int status_ = 0;
};

}  // namespace semloc::service::testing

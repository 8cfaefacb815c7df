// Server: the reasoning service behind `semloc serve`, an HTTP/JSON API
// (cpp-httplib) over the knowledge base, the plausibility filter and the
// localizer. Endpoints, bodies and errors: schema/openapi.json and
// docs/service.md.
//
// Contract:
//  - Errors are JSON {"error": code, "detail": sentence, "line": n|null}
//    (plus "path" for a bad field): 4xx for the client's mistakes (400 bad
//    JSON / field / query, 401 no or wrong token, 403 writes refused, 404,
//    405, 413 body over max_body_bytes, 415 not JSON, 422 a query limit), 5xx
//    only for ours. A refused request changes nothing.
//  - State-changing requests (POST /facts, DELETE /facts, POST /frames,
//    POST /reset) need "Authorization: Bearer <token>" when a token is set;
//    without a token they are refused (403) unless allow_unauthenticated.
//  - Concurrency: each request runs on a pool thread. Queries and
//    explanations run in parallel on `query_readers` read-only copies of the
//    KB; fact writes are serialized (one KB transaction each), frames and
//    resets are serialized on the localizer; /health, /version and /metrics
//    take no lock that a query or a frame holds.
//  - Stop() (any thread, e.g. a SIGTERM watcher) stops accepting, lets the
//    requests in flight finish, and makes Run() return; every write that was
//    answered 2xx is committed.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "localize/runner.h"

namespace semloc::service {

// The smallest body limit and worker count the server accepts (a body limit
// below 16 bytes refuses every JSON body; one worker would be held by the
// first keep-alive connection).
inline constexpr size_t kMinMaxBodyBytes = 16;
inline constexpr int kMinThreads = 2;
// The keep-alive timeouts (seconds) the server accepts.
inline constexpr int kMinKeepAliveSeconds = 1;
inline constexpr int kMaxKeepAliveSeconds = 3600;

struct ServerOptions {
  std::string kb_path;     // "" : no KB (its endpoints answer 503)
  std::string map_path;    // "" : no localizer (its endpoints answer 503)
  std::string rules_dir;   // plausibility rules; "" : the bundled rules/
  bool no_filter = false;  // frames skip the plausibility filter
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (see Bind())
  std::optional<std::string> token;
  bool allow_unauthenticated = false;
  size_t max_body_bytes = 1 << 20;  // >= kMinMaxBodyBytes
  int threads = 32;  // HTTP worker threads (keep-alive connections hold one each), >= kMinThreads
  // Seconds an idle keep-alive connection stays open. A client that reuses
  // a connection after about this long races the server's close (its
  // request meets a closed socket), so it should be longer than the gaps
  // between a robot's requests; every idle connection holds a thread.
  int keep_alive_timeout = 10;
  int query_readers = 2;      // queries evaluated at the same time
  double query_timeout = 10;  // seconds, upper bound of a request's "timeout"
  uint64_t max_tuples = 1'000'000;
  size_t max_rows = 10'000;  // upper bound of a query's "limit"
  int json_depth = 32;       // deepest nesting a request body may have
  localize::RunOptions localizer;
};

class Server {
 public:
  // Loads the KB, the map and the filter; throws semloc::Error (kInput for a
  // bad file or option).
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds host:port; returns the port (the chosen one for port 0). Throws
  // Error(kRuntime) when the address cannot be bound.
  int Bind();
  // Serves until Stop(); returns once the requests in flight are answered.
  void Run();
  // Thread-safe; may be called before, during or after Run().
  void Stop();

  // True when host is a loopback address (127.0.0.0/8, ::1, localhost).
  static bool IsLoopback(const std::string& host);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semloc::service

// `semloc serve`: the reasoning service (service/server.h) on HTTP. This file
// is the glue: options, the token file, the listen address, and the signals
// (SIGTERM / SIGINT stop the server gracefully: requests in flight finish,
// then the process exits 0). Usage: docs/service.md.
#include <signal.h>
#include <sys/stat.h>

#include <atomic>
#include <ctime>
#include <iostream>
#include <memory>
#include <thread>

#include "cli/commands.h"
#include "cli/validators.h"
#include "common/error.h"
#include "common/text.h"
#include "service/server.h"

namespace semloc::cli {
namespace {

struct ServeArgs {
  std::string kb, map, rules, listen = "127.0.0.1:8080", token_file;
  bool allow_unauthenticated = false, no_filter = false;
  size_t max_body = 1 << 20;
  int threads = 32, query_readers = 2, keep_alive_timeout = 10;
  double query_timeout = 10;
  uint64_t max_tuples = 1'000'000;
  int particles = 2000;
  std::string model = "contextual";
  uint64_t seed = 1;
};

// "127.0.0.1:8080", "[::1]:8080", "localhost:0" -> host, port.
void ParseListen(const std::string& listen, std::string& host, int& port) {
  size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon + 1 == listen.size())
    ThrowInput("--listen must be HOST:PORT (e.g. 127.0.0.1:8080), got '" + listen + "'");
  host = listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  if (host.empty()) ThrowInput("--listen needs a host, e.g. 127.0.0.1:" + listen.substr(colon + 1));
  std::string p = listen.substr(colon + 1);
  size_t used = 0;
  long value = -1;
  try {
    value = std::stol(p, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != p.size() || value < 0 || value > 65535)
    ThrowInput("--listen port must be a number in 0..65535, got '" + p + "'");
  port = static_cast<int>(value);
}

std::string ReadToken(const std::string& path) {
  std::string text = ReadFile(path);
  size_t b = text.find_first_not_of(" \t\r\n");
  size_t e = text.find_last_not_of(" \t\r\n");
  if (b == std::string::npos) ThrowInput(path + ": the token file is empty");
  std::string token = text.substr(b, e - b + 1);
  if (token.find_first_of(" \t\r\n") != std::string::npos)
    ThrowInput(path + ": the token must be one word (no spaces or line breaks)");
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && (st.st_mode & (S_IRWXG | S_IRWXO)) != 0)
    std::cerr << "semloc serve: warning: " << path << " is readable by other users; chmod 600 it\n";
  return token;
}

void Serve(const ServeArgs& a) {
  service::ServerOptions o;
  o.kb_path = a.kb;
  o.map_path = a.map;
  o.rules_dir = a.rules;
  o.no_filter = a.no_filter;
  ParseListen(a.listen, o.host, o.port);
  if (!a.token_file.empty() && a.allow_unauthenticated)
    ThrowInput("--token-file and --allow-unauthenticated contradict each other: choose one");
  if (!a.token_file.empty()) o.token = ReadToken(a.token_file);
  o.allow_unauthenticated = a.allow_unauthenticated;
  o.max_body_bytes = a.max_body;
  o.threads = a.threads;
  o.keep_alive_timeout = a.keep_alive_timeout;
  o.query_readers = a.query_readers;
  o.query_timeout = a.query_timeout;
  o.max_tuples = a.max_tuples;
  if (a.model != "contextual" && a.model != "metric")
    ThrowInput("unknown --model '" + a.model + "': use contextual or metric");
  o.localizer.model = a.model;
  o.localizer.filter.particles = a.particles;
  o.localizer.filter.max_particles = a.particles;
  o.localizer.filter.min_particles = localize::DefaultMinParticles(a.particles, a.particles);
  o.localizer.filter.seed = a.seed;

  // Signals are taken by a watcher thread (sigtimedwait), never by a
  // handler: block them before any server thread exists so that every
  // thread inherits the mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a client that hangs up is not our death

  service::Server server(o);
  int port = server.Bind();
  if (!service::Server::IsLoopback(o.host)) {
    std::cerr << "semloc serve: warning: listening on " << o.host
              << ", reachable from other machines; traffic is plain HTTP"
              << (o.token ? "" : " and anyone who can connect may read the knowledge base") << "\n";
  }
  if (!o.token && !o.allow_unauthenticated)
    std::cerr << "semloc serve: no --token-file: state-changing requests (POST /facts, "
                 "DELETE /facts, POST /frames, POST /reset) are refused\n";
  std::string shown = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
  std::cerr << "semloc serve: listening on http://" << shown << ":" << port << std::endl;

  std::atomic<bool> done{false};
  std::thread watcher([&] {
    timespec wait{0, 200'000'000};
    while (!done.load()) {
      int sig = sigtimedwait(&stop_signals, nullptr, &wait);
      if (sig == SIGTERM || sig == SIGINT) {
        std::cerr << "semloc serve: " << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
                  << ": finishing the requests in flight" << std::endl;
        server.Stop();
        return;
      }
    }
  });
  try {
    server.Run();
  } catch (...) {
    done = true;
    watcher.join();
    throw;
  }
  done = true;
  watcher.join();
  std::cerr << "semloc serve: stopped" << std::endl;
}

}  // namespace

void RegisterServeCommands(CLI::App& app) {
  auto args = std::make_shared<ServeArgs>();
  CLI::App* serve = app.add_subcommand(
      "serve",
      "Run the reasoning service: HTTP/JSON over the knowledge base, the plausibility\n"
      "filter and the localizer (endpoints: schema/openapi.json, docs/service.md).\n"
      "Listens on loopback unless told otherwise. Requests that change state need\n"
      "\"Authorization: Bearer <token>\" with --token-file, and are refused without one\n"
      "unless --allow-unauthenticated. SIGTERM or Ctrl-C stops it gracefully.");
  serve->add_option("--kb", args->kb, "Knowledge base file (from `semloc kb init`)")->required();
  serve->add_option("--map", args->map, "Map file for the localizer and the filter")->required();
  serve->add_option("--rules", args->rules,
                    "Directory of the plausibility and context rules (default: bundled rules/)");
  serve->add_option("--listen", args->listen, "HOST:PORT to listen on (port 0: any free port)")
      ->capture_default_str();
  serve->add_option("--token-file", args->token_file,
                    "File holding the bearer token that state-changing requests must send");
  serve->add_flag("--allow-unauthenticated", args->allow_unauthenticated,
                  "Accept state-changing requests without a token (trusted networks only)");
  serve->add_option("--max-body", args->max_body, "Largest request body in bytes (else 413)")
      ->check(AtLeast(service::kMinMaxBodyBytes))
      ->capture_default_str();
  serve->add_option("--threads", args->threads, "HTTP worker threads")
      ->check(AtLeast(service::kMinThreads))
      ->capture_default_str();
  serve
      ->add_option("--keep-alive-timeout", args->keep_alive_timeout,
                   "Seconds an idle keep-alive connection stays open (longer than the gaps\n"
                   "between a client's requests, or its next request may meet a closed socket)")
      ->check(CLI::Range(service::kMinKeepAliveSeconds, service::kMaxKeepAliveSeconds))
      ->capture_default_str();
  serve
      ->add_option("--query-readers", args->query_readers,
                   "Queries evaluated in parallel (each holds a copy of the KB in memory)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  serve->add_option("--query-timeout", args->query_timeout, "Seconds a query may take (else 422)")
      ->check(FinitePositive())
      ->capture_default_str();
  serve->add_option("--max-tuples", args->max_tuples, "Tuples a query may derive (else 422)")
      ->check(AtLeastOne())
      ->capture_default_str();
  serve->add_option("--particles", args->particles, "Particles of the localizer")
      ->check(AtLeastOne())
      ->capture_default_str();
  serve->add_option("--model", args->model, "Measurement model: contextual or metric")
      ->capture_default_str();
  serve->add_option("--seed", args->seed, "Seed of the localizer")
      ->check(AtLeastZero())
      ->capture_default_str();
  serve->add_flag("--no-filter", args->no_filter, "Frames skip the plausibility filter");
  serve->callback([args] { Serve(*args); });
}

}  // namespace semloc::cli

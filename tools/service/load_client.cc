// semloc_service_load: N concurrent HTTP clients against a running
// `semloc serve` for a fixed time, mixing POST /query and POST /frames (and
// GET /health), one keep-alive connection per client. Prints one JSON
// object: requests, failures (no answer or a non-2xx status), requests/s,
// p50/p99 latency in ms overall and per kind. Exit 1 when any request failed.
//
//   semloc_service_load --port 8080 --clients 16 --seconds 10
//     --frames data/logs/mrclam6_robot1_60s.jsonl --token-file token
//     --query 'triple(C, "rdfs:subClassOf", D)' --frame-every 4
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Sample {
  int kind;  // 0 query, 1 frame, 2 health
  double ms;
  bool ok;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t i = static_cast<size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

[[noreturn]] void Usage(const std::string& why) {
  std::cerr << "semloc_service_load: " << why
            << "\nusage: semloc_service_load --port P [--host H] [--clients 16] [--seconds 10]"
               " [--frames LOG.jsonl] [--token-file F] [--query Q]... [--frame-every 4]\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string host = "127.0.0.1", frames_path, token;
  int port = 0, clients = 16, frame_every = 4;
  double seconds = 10;
  std::vector<std::string> queries;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--host")
      host = value();
    else if (a == "--port")
      port = std::stoi(value());
    else if (a == "--clients")
      clients = std::stoi(value());
    else if (a == "--seconds")
      seconds = std::stod(value());
    else if (a == "--frames")
      frames_path = value();
    else if (a == "--frame-every")
      frame_every = std::stoi(value());
    else if (a == "--query")
      queries.push_back(value());
    else if (a == "--token-file") {
      std::ifstream in(value());
      in >> token;
    } else
      Usage("unknown option " + a);
  }
  if (port <= 0 || clients < 1 || seconds <= 0) Usage("--port is required");
  if (queries.empty()) queries.push_back("n(X)");
  std::vector<std::string> frames;
  if (!frames_path.empty()) {
    std::ifstream in(frames_path);
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) frames.push_back(line);
    if (frames.empty()) Usage(frames_path + ": no frames");
  }

  std::atomic<size_t> next_frame{0};
  std::vector<std::vector<Sample>> samples(static_cast<size_t>(clients));
  auto start = std::chrono::steady_clock::now();
  auto deadline = start + std::chrono::duration<double>(seconds);
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      httplib::Client client(host, port);
      client.set_keep_alive(true);
      // httplib writes a request's headers and body in two send() calls;
      // with Nagle's algorithm on, the body waits for the ACK of the
      // headers, which the server's kernel delays by up to 40 ms (delayed
      // ACK): every POST would take ~40 ms whatever the server does.
      client.set_tcp_nodelay(true);
      client.set_read_timeout(30, 0);
      httplib::Headers auth;
      if (!token.empty()) auth.insert({"Authorization", "Bearer " + token});
      std::vector<Sample>& mine = samples[static_cast<size_t>(c)];
      auto last_answer = std::chrono::steady_clock::now();  // idle time of the connection
      for (size_t n = static_cast<size_t>(c); std::chrono::steady_clock::now() < deadline; ++n) {
        int kind = 0;
        if (!frames.empty() && frame_every > 0 && n % static_cast<size_t>(frame_every) == 0)
          kind = 1;
        else if (n % 16 == 5)
          kind = 2;
        auto t0 = std::chrono::steady_clock::now();
        httplib::Result r = [&] {
          if (kind == 1) {
            const std::string& body = frames[next_frame++ % frames.size()];
            return client.Post("/frames", auth, body, "application/json");
          }
          if (kind == 2) return client.Get("/health");
          nlohmann::json body = {{"q", queries[n % queries.size()]}};
          return client.Post("/query", body.dump(), "application/json");
        }();
        double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
        bool ok = r && r->status / 100 == 2;
        if (!ok && mine.size() < 100000) {
          double at = std::chrono::duration<double>(t0 - start).count();
          double idle = std::chrono::duration<double, std::milli>(t0 - last_answer).count();
          std::cerr << "failed: client " << c << " request " << mine.size() << " at " << at
                    << " s (connection idle " << idle << " ms before it), took " << ms
                    << " ms: kind " << kind << " "
                    << (r ? std::to_string(r->status) + " " + r->body.substr(0, 200)
                          : httplib::to_string(r.error()))
                    << "\n";
        }
        mine.push_back({kind, ms, ok});
        last_answer = std::chrono::steady_clock::now();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::vector<double> all, by_kind[3];
  size_t failures = 0;
  for (const auto& v : samples) {
    for (const Sample& s : v) {
      all.push_back(s.ms);
      by_kind[s.kind].push_back(s.ms);
      failures += s.ok ? 0 : 1;
    }
  }
  auto summary = [&](const std::vector<double>& v) {
    return nlohmann::json{
        {"requests", v.size()}, {"p50_ms", Percentile(v, 0.5)}, {"p99_ms", Percentile(v, 0.99)}};
  };
  nlohmann::json out = {{"clients", clients},
                        {"seconds", elapsed},
                        {"requests", all.size()},
                        {"failures", failures},
                        {"requests_per_second", static_cast<double>(all.size()) / elapsed},
                        {"p50_ms", Percentile(all, 0.5)},
                        {"p99_ms", Percentile(all, 0.99)},
                        {"query", summary(by_kind[0])},
                        {"frames", summary(by_kind[1])},
                        {"health", summary(by_kind[2])}};
  std::cout << out.dump(2) << "\n";
  return failures == 0 ? 0 : 1;
}

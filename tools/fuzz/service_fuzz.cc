// Fuzz target: a request to the reasoning service (`semloc serve`). The
// input's first line is "METHOD /path?query" (GET, POST or DELETE), the rest
// is the body, sent as JSON with the write token to one in-process server
// over the test KB and the MRCLAM map (service_test_support.h). The server
// must answer every request: 4xx with a JSON {"error", "detail"} for the
// client's mistakes, never 5xx (docs/service.md: 5xx only for ours) and
// never a crash or a sanitizer report in a handler.
#include <httplib.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "fuzz_target.h"
#include "service/service_test_support.h"

namespace {

constexpr const char* kToken = "s3cret";

// One server for the whole run (starting one per input would cost more
// than the request); state that requests change (facts, the belief) carries
// over from input to input, as in a long-running service.
class FuzzedServer {
 public:
  FuzzedServer() {
    const char* dir = std::getenv("TMPDIR");
    kb_path_ = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/semloc_fuzz_kb_" +
               std::to_string(::getpid()) + ".sqlite";
    semloc::service::testing::MakeTestKb(kb_path_, 20);
    semloc::service::ServerOptions options = semloc::service::testing::TestOptions(kb_path_);
    options.token = kToken;
    options.threads = 4;
    options.query_timeout = 2;
    options.max_tuples = 20'000;
    server_ = std::make_unique<semloc::service::testing::InProcessServer>(options);
  }
  ~FuzzedServer() {
    server_.reset();
    std::remove(kb_path_.c_str());
  }
  int port() const { return server_->port(); }

 private:
  std::string kb_path_;
  std::unique_ptr<semloc::service::testing::InProcessServer> server_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static FuzzedServer server;
  const std::string input(semloc::fuzz::AsText(data, size));
  const size_t eol = input.find('\n');
  const std::string request_line = input.substr(0, eol);
  const std::string body = eol == std::string::npos ? "" : input.substr(eol + 1);
  const size_t space = request_line.find(' ');
  if (space == std::string::npos) return 0;
  const std::string method = request_line.substr(0, space);
  const std::string target = request_line.substr(space + 1);
  // httplib sends the target as given; one it cannot put on a request line
  // is the client's problem, not the server's.
  if (target.empty() || target[0] != '/' ||
      target.find_first_of(std::string(" \r\n\t\0", 5)) != std::string::npos) {
    return 0;
  }

  httplib::Client client("127.0.0.1", server.port());
  client.set_read_timeout(30, 0);
  const httplib::Headers headers = {{"Authorization", std::string("Bearer ") + kToken}};
  auto send = [&]() -> httplib::Result {
    if (method == "GET") return client.Get(target, headers);
    if (method == "POST") return client.Post(target, headers, body, "application/json");
    return client.Delete(target, headers, body, "application/json");
  };
  if (method != "GET" && method != "POST" && method != "DELETE") return 0;
  const httplib::Result result = send();
  if (!result) semloc::fuzz::Fail(("no answer: " + httplib::to_string(result.error())).c_str());
  if (result->status >= 500) {
    semloc::fuzz::Fail(
        ("answered " + std::to_string(result->status) + ": " + result->body).c_str());
  }
  if (result->status >= 400) {
    const nlohmann::json error = nlohmann::json::parse(result->body, nullptr, false);
    if (!error.is_object() || !error.contains("error") || !error.contains("detail")) {
      semloc::fuzz::Fail(("an error answer that is not an error object: " + result->body).c_str());
    }
  }
  return 0;
}

// The service end to end over real HTTP: a Server on a free loopback port
// in-process, and httplib's client.
#include "service/server.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <sqlite3.h>

#include <chrono>
#include <fstream>
#include <future>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/text.h"
#include "rules/knowledge_base.h"
#include "service/service_test_support.h"
#include "support/process.h"

namespace semloc::service {
namespace {

using nlohmann::json;
using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::SourcePath;
using semloc::testing::WriteFile;
using testing::InProcessServer;
using testing::MakeTestKb;
using testing::TestOptions;

const httplib::Headers kAuth = {{"Authorization", "Bearer s3cret"}};

// Lines of the MRCLAM sample log, as request bodies.
std::vector<std::string> LogLines(size_t n) {
  std::ifstream in(SourcePath("data/logs/mrclam6_robot1_60s.jsonl"));
  std::vector<std::string> lines;
  std::string line;
  while (lines.size() < n && std::getline(in, line)) lines.push_back(line);
  return lines;
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc-server-test");
    kb_path_ = dir_ + "/kb.sqlite";
    MakeTestKb(kb_path_);
  }
  void Start(ServerOptions options) {
    server_ = std::make_unique<InProcessServer>(std::move(options));
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(10, 0);
  }
  void Start() { Start(TestOptions(kb_path_)); }

  httplib::Result Post(const std::string& path, const std::string& body,
                       const httplib::Headers& headers = kAuth) {
    return client_->Post(path.c_str(), headers, body, "application/json");
  }
  json Json(const httplib::Result& r) { return json::parse(r->body); }
  // What the state is: the facts, the belief and the counters.
  std::string Snapshot() {
    std::string s;
    for (const char* q : {"edge(X, Y)", "n(X)", "path(X, Y)"})
      s += Post("/query", json{{"q", q}}.dump())->body;
    s += client_->Get("/belief")->body;
    std::string metrics = client_->Get("/metrics")->body;
    for (const char* name : {"semloc_facts ", "semloc_frames_total ", "semloc_kb_writes_total "}) {
      size_t at = metrics.find(std::string("\n") + name);
      EXPECT_NE(at, std::string::npos) << name;
      s += metrics.substr(at, metrics.find('\n', at + 1) - at);
    }
    return s;
  }

  std::string dir_, kb_path_;
  std::unique_ptr<InProcessServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

// A second server cannot take a port one already listens on (httplib's
// default SO_REUSEPORT let it, and the kernel split the requests between the
// two servers and their knowledge bases).
TEST_F(ServerTest, ASecondServerOnTheSamePortIsRefused) {
  Start();
  ServerOptions second = TestOptions(kb_path_);
  second.port = server_->port();
  Server other(std::move(second));
  try {
    other.Bind();
    ADD_FAILURE() << "a second server bound port " << server_->port();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("(in use, or not an address of this machine)"),
              std::string::npos)
        << e.what();
  }
}

// A chunked body (no Content-Length) is refused before it is read: httplib
// caps only a Content-Length, and a 400 MiB chunked body was read whole.
TEST_F(ServerTest, AChunkedBodyIsRefusedWithoutBeingRead) {
  Start();
  size_t sent = 0;
  auto endless = [&sent](size_t, httplib::DataSink& sink) {
    const std::string chunk(1 << 16, 'x');
    if (sent > (64u << 20)) return false;  // never reached: the server closes first
    sent += chunk.size();
    return sink.write(chunk.data(), chunk.size());
  };
  httplib::Result r = client_->Post("/query", kAuth, endless, "application/json");
  if (r) {  // the server may close before the client reads its reply
    EXPECT_EQ(r->status, 411);
    EXPECT_EQ(Json(r)["error"], "length_required") << r->body;
  }
  EXPECT_LT(sent, 64u << 20);
  // The server goes on serving.
  httplib::Client fresh("127.0.0.1", server_->port());
  httplib::Result health = fresh.Get("/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

TEST_F(ServerTest, HealthVersionMetrics) {
  Start();
  auto h = client_->Get("/health");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  EXPECT_EQ(Json(h)["status"], "ok");
  auto v = client_->Get("/version");
  EXPECT_EQ(Json(v)["name"], "semloc");
  EXPECT_EQ(Json(v)["map"], "mrclam");
  auto m = client_->Get("/metrics");
  EXPECT_EQ(m->status, 200);
  EXPECT_NE(m->get_header_value("Content-Type").find("text/plain"), std::string::npos);
  EXPECT_NE(m->body.find("semloc_requests_total{endpoint=\"GET /health\",code=\"200\"} 1\n"),
            std::string::npos)
      << m->body;
  // 2 edges + 100 numbers.
  EXPECT_NE(m->body.find("\nsemloc_facts 102\n"), std::string::npos) << m->body;
  EXPECT_NE(m->body.find("\nsemloc_particles 300\n"), std::string::npos);
}

TEST_F(ServerTest, QueryExplainAndFactsRoundTrip) {
  Start();
  auto q = Post("/query", R"j({"q": "path(a, X)"})j");
  ASSERT_EQ(q->status, 200) << q->body;
  json rows = Json(q);
  EXPECT_EQ(rows["columns"], json::array({"X"}));
  EXPECT_EQ(rows["rows"], json::parse(R"j([["b"], ["c"]])j"));
  EXPECT_EQ(Json(Post("/query", R"j({"q": "n(X), X > 97"})j"))["rows"],
            json::parse("[[98], [99]]"));
  EXPECT_EQ(Json(Post("/query", R"j({"q": "path(a, c)"})j"))["holds"], true);
  json limited = Json(Post("/query", R"j({"q": "n(X)", "limit": 3})j"));
  EXPECT_EQ(limited["rows"].size(), 3u);
  EXPECT_EQ(limited["count"], 100);
  EXPECT_EQ(limited["truncated"], true);

  // A write, then derived facts follow it.
  auto w = Post("/facts", R"j({"facts": [{"relation": "edge", "args": ["c", "d"]}]})j");
  ASSERT_EQ(w->status, 200) << w->body;
  EXPECT_EQ(Json(w)["added"], 1);
  EXPECT_EQ(Json(w)["facts"], 103);
  EXPECT_EQ(Json(Post("/query", R"j({"q": "path(a, d)"})j"))["holds"], true);
  auto e = client_->Get("/explain?fact=path(a,%20d)");
  ASSERT_EQ(e->status, 200) << e->body;
  EXPECT_FALSE(Json(e)["proofs"].empty());
  EXPECT_NE(e->body.find("edge"), std::string::npos);

  auto d =
      client_->Delete("/facts", kAuth, R"j({"facts": [{"relation": "edge", "args": ["c", "d"]}]})j",
                      "application/json");
  ASSERT_EQ(d->status, 200) << d->body;
  EXPECT_EQ(Json(d)["removed"], 1);
  EXPECT_EQ(Json(Post("/query", R"j({"q": "path(a, d)"})j"))["holds"], false);

  // Committed: a fresh open of the file sees the write.
  Post("/facts", R"j({"facts": [{"relation": "edge", "args": ["x", "y"]}]})j");
  server_->Stop();
  auto kb = rules::KnowledgeBase::Open(kb_path_, true);
  EXPECT_TRUE(kb->Query("edge(x, y)").rows.size() == 1);
  EXPECT_TRUE(kb->Query("edge(c, d)").rows.empty());
}

TEST_F(ServerTest, FramesBeliefAndReset) {
  Start();
  std::vector<std::string> lines = LogLines(20);
  json last;
  for (const std::string& line : lines) {
    auto r = Post("/frames", line);
    ASSERT_EQ(r->status, 200) << r->body;
    last = Json(r);
  }
  EXPECT_TRUE(last["accepted"].is_array());
  EXPECT_TRUE(last["rejected"].is_array());
  EXPECT_EQ(last["belief"]["frames"], 20);
  EXPECT_TRUE(last["belief"]["location"]["node"].is_string());
  EXPECT_GT(last["belief"]["entropy"].get<double>(), 0);
  // A detection the rules find implausible comes back rejected with a reason.
  json frame = json::parse(lines[5]);
  frame["detections"].push_back(
      {{"id", "fake1"}, {"label", "unicorn"}, {"score", 0.9}, {"range", 2.0}, {"bearing", 0.1}});
  json f = Json(Post("/frames", frame.dump()));
  bool rejected = false;
  for (const json& r : f["rejected"]) {
    if (r["id"] != "fake1") continue;
    rejected = true;
    EXPECT_NE(r["reason"].get<std::string>().find("unicorn"), std::string::npos);
  }
  EXPECT_TRUE(rejected) << f.dump();
  for (const json& id : f["accepted"]) EXPECT_NE(id, "fake1");

  json belief = Json(client_->Get("/belief"));
  EXPECT_EQ(belief["map"], "mrclam");
  EXPECT_EQ(belief["particles"].size(), last["belief"]["particles"].get<size_t>());
  EXPECT_EQ(Json(client_->Get("/belief?view=summary"))["frames"], 21);

  // A frame whose odometry no robot on the map can make: 400, and the belief
  // is what it was (no NaN, no frame counted).
  const json before = Json(client_->Get("/belief"));
  json huge = json::parse(lines[6]);
  huge["odom"] = {{"dx", 1e160}, {"dy", 0}, {"dtheta", 0}};
  auto refused = Post("/frames", huge.dump());
  EXPECT_EQ(refused->status, 400) << refused->body;
  EXPECT_NE(refused->body.find("odometry increment"), std::string::npos) << refused->body;
  EXPECT_EQ(Json(refused)["path"], "odom") << refused->body;
  EXPECT_EQ(Json(client_->Get("/belief")), before);
  EXPECT_EQ(Json(client_->Get("/belief?view=summary"))["frames"], 21);

  auto reset = Post("/reset", R"j({"init": "pose", "pose": {"x": 1, "y": -2, "theta": 0.5},
                                  "sigma_xy": 0.05})j");
  ASSERT_EQ(reset->status, 200) << reset->body;
  EXPECT_NEAR(Json(reset)["estimate"]["x"].get<double>(), 1, 0.1);
  EXPECT_EQ(Json(reset)["frames"], 0);
  EXPECT_EQ(Post("/reset", "")->status, 200);  // no body: global
  // A pose off the map is refused and the belief stays as it was.
  const json global = Json(client_->Get("/belief"));
  auto off = Post("/reset", R"j({"init": "pose", "pose": {"x": 40, "y": 2, "theta": 0}})j");
  EXPECT_EQ(off->status, 400) << off->body;
  EXPECT_NE(off->body.find("outside the map's bounds [-0.5, 5.5] x [-5, 6.5]"), std::string::npos)
      << off->body;
  EXPECT_EQ(Json(off)["path"], "pose") << off->body;
  EXPECT_EQ(Json(client_->Get("/belief")), global);
}

TEST_F(ServerTest, ErrorsAreJsonWithTheRightStatus) {
  ServerOptions o = TestOptions(kb_path_);
  o.max_body_bytes = 4096;
  Start(o);
  auto nf = client_->Get("/helth");
  EXPECT_EQ(nf->status, 404);
  EXPECT_EQ(Json(nf)["error"], "not_found");
  EXPECT_NE(Json(nf)["detail"].get<std::string>().find("did you mean '/health'"),
            std::string::npos);
  EXPECT_TRUE(Json(nf)["line"].is_null());
  auto param = client_->Get("/health?x=1");
  EXPECT_EQ(param->status, 400);
  EXPECT_NE(
      Json(param)["detail"].get<std::string>().find("unknown parameter (this endpoint takes none)"),
      std::string::npos)
      << param->body;
  auto na = client_->Get("/facts");
  EXPECT_EQ(na->status, 405);
  EXPECT_EQ(na->get_header_value("Allow"), "POST, DELETE");
  auto big = Post("/query", json{{"q", std::string(5000, 'x')}}.dump());
  EXPECT_EQ(big->status, 413);
  EXPECT_EQ(Json(big)["error"], "body_too_large");
  auto type = client_->Post("/query", R"j({"q": "n(X)"})j", "text/plain");
  EXPECT_EQ(type->status, 415);
  auto bad = Post("/query", "{\n\"q\": \"n(X)\",\n\"limit\": [}");
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(Json(bad)["line"], 3);
  auto field = Post("/facts", R"j({"facts": [{"relation": "edge", "args": ["a", "b"]},
                                            {"relation": "edge", "args": ["a", true]}]})j");
  EXPECT_EQ(field->status, 400);
  EXPECT_EQ(Json(field)["path"], "facts[1].args[1]");
  auto query = Post("/query", R"j({"q": "pth(X, Y)"})j");
  EXPECT_EQ(query->status, 400);
  EXPECT_NE(Json(query)["detail"].get<std::string>().find("path"), std::string::npos);
  auto frame = Post("/frames", R"j({"t": 1, "odom": null, "detections": [{"id": "d1",
      "label": "tube_15", "score": 0.5, "range": -1, "bearing": 0}]})j");
  EXPECT_EQ(frame->status, 400);
  EXPECT_EQ(Json(frame)["path"], "detections[0].range");
}

// The map is checked against the ontology as every command checks it
// (contextmap/checked_map.h), by the server itself, not only by `semloc serve`.
// Stored rules that no longer analyse (here edited in the file behind the
// KB's back) stop the server at start, naming the rule; it used to start and
// fail every query with 400.
TEST_F(ServerTest, StoredRulesThatNoLongerAnalyseStopTheServerAtStart) {
  WriteFile(dir_ + "/dd.dl", ".decl dd(a: number)\ndd(X) :- n(X).\n");
  auto load = RunSemloc({"kb", "load", "--kb", kb_path_, dir_ + "/dd.dl"});
  ASSERT_EQ(load.exit_code, 0) << load.err;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(kb_path_.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db,
                         "UPDATE semloc_rules SET text = '.decl dd(a: number)\ndd(X) :- nn(X).\n' "
                         "WHERE origin LIKE '%dd.dl'",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  try {
    Server server(TestOptions(kb_path_));
    FAIL() << "the server started on rules that do not analyse";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("dd.dl:2:10: error: relation 'nn' is not declared"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(ServerTest, AMapWithAClassTheOntologyLacksIsRefused) {
  json doc = json::parse(ReadFile(SourcePath("data/maps/mrclam.json")));
  doc["landmarks"][0]["class"] = "unicorn";
  ServerOptions o = TestOptions(kb_path_);
  o.map_path = dir_ + "/unicorn.json";
  WriteFile(o.map_path, doc.dump(2));
  try {
    Server server(o);
    FAIL() << "the server took the map";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find(o.map_path +
                                         ": $.landmarks[0].class: class 'unicorn' is not in the "
                                         "ontology"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(ServerTest, StateChangesNeedTheToken) {
  Start();
  const std::string fact = R"j({"facts": [{"relation": "edge", "args": ["p", "q"]}]})j";
  auto none = Post("/facts", fact, {});
  EXPECT_EQ(none->status, 401);
  EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer");
  EXPECT_EQ(Post("/facts", fact, {{"Authorization", "Bearer s3cre"}})->status, 401);
  EXPECT_EQ(Post("/frames", LogLines(1)[0], {{"Authorization", "s3cret"}})->status, 401);
  EXPECT_EQ(Post("/reset", "", {})->status, 401);
  // Reads need none.
  EXPECT_EQ(Post("/query", R"j({"q": "edge(p, q)"})j", {})->status, 200);
  EXPECT_EQ(Json(Post("/query", R"j({"q": "edge(p, q)"})j", {}))["holds"], false);
}

TEST_F(ServerTest, WithoutATokenWritesAreRefusedUnlessAllowed) {
  ServerOptions o = TestOptions(kb_path_);
  o.token.reset();
  Start(o);
  auto r = Post("/facts", R"j({"facts": [{"relation": "edge", "args": ["p", "q"]}]})j", {});
  EXPECT_EQ(r->status, 403);
  EXPECT_EQ(Json(r)["error"], "writes_refused");
  EXPECT_EQ(Post("/query", R"j({"q": "n(1)"})j", {})->status, 200);
  server_.reset();
  o.allow_unauthenticated = true;
  Start(o);
  EXPECT_EQ(
      Post("/facts", R"j({"facts": [{"relation": "edge", "args": ["p", "q"]}]})j", {})->status,
      200);
}

// The corpus of malformed requests: each gets a 4xx, the server stays up,
// and nothing changes.
TEST_F(ServerTest, MalformedCorpusGets4xxAndChangesNothing) {
  ServerOptions o = TestOptions(kb_path_);
  o.max_body_bytes = 64 * 1024;
  Start(o);
  std::string frame_line = LogLines(1)[0];
  Post("/frames", frame_line);  // some state to keep
  const std::string before = Snapshot();

  struct Case {
    std::string method, path, body;
    httplib::Headers headers = kAuth;
    std::string type = "application/json";
  };
  std::string deep = "{\"q\": " + std::string(5000, '[') + std::string(5000, ']') + "}";
  std::vector<Case> corpus = {
      {"POST", "/query", R"j({"q": "path(X)"})j"},  // arity
      {"POST", "/query", R"j({"q": "path(X, Y")j"},
      {"POST", "/query", R"j({"q": 5})j"},
      {"POST", "/query", R"j({"q": "n(X)", "extra": 1})j"},
      {"POST", "/query", R"j({})j"},
      {"POST", "/query", R"j(["n(X)"])j"},
      {"POST", "/query", R"j({"q": "n(X)", "limit": 1e999})j"},
      {"POST", "/query", R"j({"q": "n(X)", "limit": 99999999999999999999999})j"},
      {"POST", "/query", R"j({"q": "n(X)", "limit": -5})j"},
      {"POST", "/query", R"j({"q": NaN})j"},
      {"POST", "/query", deep},
      {"POST", "/query", "{\"q\": \"n(\xff\xfe)\"}"},
      {"POST", "/query", R"j({"q": "path(X, Y). path(a, a)."})j"},
      {"POST", "/query", R"j({"q": "evil(X) :- edge(X, Y)"})j"},
      {"POST", "/query", R"j({"q": ".decl evil(x: number)"})j"},
      {"POST", "/query", R"j({"q": "n(X)\n.output n"})j"},
      {"POST", "/query", R"j({"q": "nosuch(X)"})j"},
      {"POST", "/query", R"j({"q": ""})j"},
      {"POST", "/query", R"j({"q": "n(X)"})j", kAuth, "text/plain"},
      {"POST", "/query", R"j({"q": "n(X)", "q": "edge(X, Y)"})j"},
      {"POST", "/query", "{\"q\": \"n(X)\"} trailing"},
      {"POST", "/facts", R"j({"facts": [{"relation": "edge", "args": ["a"]}]})j"},
      {"POST", "/facts", R"j({"facts": [{"relation": "path", "args": ["x", "y"]}]})j"},
      {"POST", "/facts", R"j({"facts": [{"relation": "edge", "args": ["a", null]}]})j"},
      {"POST", "/facts",
       R"j({"facts": [{"relation": "x); DROP TABLE rel_edge; --", "args": [1]}]})j"},
      {"POST", "/facts",
       R"j({"facts": [{"relation": "edge", "args": ["d", "e"]}, {"relation": "edge", "args": [1, 2]}]})j"},
      {"POST", "/facts", R"j({"facts": []})j"},
      {"POST", "/facts", R"j({"facts": {"relation": "edge", "args": ["a", "b"]}})j"},
      {"POST", "/facts", R"j({"facts": [{"relation": "n", "args": [1e400]}]})j"},
      {"POST", "/facts", R"j({"facts": [{"relation": "n", "args": [2.5]}], "force": true})j"},
      {"POST", "/facts", R"j({"facts": [{"relation": "edge", "args": ["d", "e"]}]})j", {}},
      {"POST",
       "/facts",
       R"j({"facts": [{"relation": "edge", "args": ["d", "e"]}]})j",
       {{"Authorization", "Bearer wrong"}}},
      {"DELETE", "/facts", R"j({"facts": [{"relation": "nosuch", "args": ["a"]}]})j"},
      {"DELETE", "/facts", R"j({"facts": [{"relation": "path", "args": ["a", "b"]}]})j"},
      {"POST", "/frames", R"j({"t": 1})j"},
      {"POST", "/frames", R"j({"t": "x", "odom": null, "detections": []})j"},
      {"POST", "/frames", R"j({"t": 1, "odom": {"v": 1}, "detections": []})j"},
      {"POST", "/frames", R"j({"t": 1, "odom": null, "detections": [], "colour": "red"})j"},
      {"POST", "/frames", R"j({"t": 1, "odom": null, "detections": [
          {"id": "d", "label": "tube_15", "score": 0.5, "range": 1, "bearing": 0},
          {"id": "d", "label": "tube_15", "score": 0.5, "range": 1, "bearing": 0}]})j"},
      {"POST", "/frames", R"j({"t": 1, "odom": null, "detections": [
          {"id": "d", "label": "tube_15", "score": 7, "range": 1, "bearing": 0}]})j"},
      {"POST", "/frames", "null"},
      {"POST", "/frames", frame_line.substr(0, frame_line.size() / 2)},
      {"POST", "/reset", R"j({"init": "teleport"})j"},
      {"POST", "/reset", R"j({"init": "pose"})j"},
      {"POST", "/reset", R"j({"init": "pose", "pose": {"x": 1, "y": 2}})j"},
      {"POST", "/reset", R"j({"init": "pose", "pose": {"x": 1e8, "y": 2, "theta": 0}})j"},
      {"POST", "/reset", R"j({"init": "global", "pose": {"x": 1, "y": 2, "theta": 0}})j"},
      {"GET", "/explain", ""},
      {"GET", "/explain?fact=path(a,b)&depth=abc", ""},
      {"GET", "/explain?fact=path(a,b)&colour=red", ""},
      {"GET", "/explain?fact=%FF%FE", ""},
      {"GET", "/explain?fact=path(X,%20Y)%20:-%20edge(X,%20Y)", ""},
      {"GET", "/belief?view=everything", ""},
      {"GET", "/nosuch", ""},
      {"PUT", "/facts", R"j({"facts": []})j"},
      {"POST", "/plan", R"j({"max_forward": 0})j"},
      {"POST", "/plan", R"j({"max_forward": 2.5})j"},
      {"POST", "/plan", R"j({"p_detect": 1.5})j"},
      {"POST", "/plan", R"j({"bin_xy": 0})j"},
      {"POST", "/plan", R"j({"alpha": "high"})j"},
      {"POST", "/plan", R"j({"actions": ["forwrd_1"]})j"},
      {"POST", "/plan", R"j({"actions": [3]})j"},
      {"POST", "/plan", R"j({"actions": []})j"},
      {"POST", "/plan", R"j({"actions": "forward_1"})j"},
      {"POST", "/plan", R"j({"limit": 0})j"},
      {"POST", "/plan", R"j({"max_steps": 2})j"},
      {"POST", "/plan", R"j({"limit": 1})j", kAuth, "text/plain"},
      {"POST", "/plan", "{\"limit\": "},
      {"GET", "/plan", ""},
      {"POST", "/query", json{{"q", std::string(70000, 'x')}}.dump()},
  };
  ASSERT_GE(corpus.size(), 30u);
  for (const Case& c : corpus) {
    httplib::Result r = [&] {
      if (c.method == "GET") return client_->Get(c.path.c_str(), c.headers);
      if (c.method == "POST")
        return client_->Post(c.path.c_str(), c.headers, c.body, c.type.c_str());
      if (c.method == "DELETE")
        return client_->Delete(c.path.c_str(), c.headers, c.body, c.type.c_str());
      return client_->Put(c.path.c_str(), c.headers, c.body, c.type.c_str());
    }();
    std::string label = c.method + " " + c.path + " " + c.body.substr(0, 80);
    ASSERT_TRUE(r) << label;
    EXPECT_GE(r->status, 400) << label << "\n" << r->body;
    EXPECT_LT(r->status, 500) << label << "\n" << r->body;
    json e = json::parse(r->body, nullptr, false);
    ASSERT_FALSE(e.is_discarded()) << label << "\n" << r->body;
    EXPECT_TRUE(e.contains("error") && e.contains("detail") && e.contains("line")) << r->body;
    EXPECT_EQ(client_->Get("/health")->status, 200) << label;
  }
  EXPECT_EQ(Snapshot(), before);
}

// POST /plan ranks the session's belief exactly as `semloc plan` ranks the
// same belief saved by GET /belief: same actions in the same order, same
// expected entropy, gain and cost.
TEST_F(ServerTest, PlanRanksTheBeliefLikeTheCli) {
  Start();
  for (const std::string& line : LogLines(15)) ASSERT_EQ(Post("/frames", line)->status, 200);
  auto belief = client_->Get("/belief");
  ASSERT_EQ(belief->status, 200);
  auto plan = Post("/plan", "", {});  // no body, no token: a read
  ASSERT_EQ(plan->status, 200) << plan->body;
  json p = Json(plan);
  EXPECT_EQ(p["belief"]["frames"], 15);
  EXPECT_EQ(p["belief"]["particles"], Json(belief)["particles"].size());
  const json& actions = p["actions"];
  ASSERT_EQ(actions.size(), 10u);  // forward 1..3 and 7 turns
  for (size_t i = 0; i < actions.size(); ++i) {
    EXPECT_EQ(actions[i]["rank"], i + 1);
    // Eq 17 as the planner defines it (planner.h): the gain may be negative
    // on a map without p_detect, where an empty frame leaves the belief as it
    // is instead of updating it.
    EXPECT_NEAR(
        actions[i]["information_gain"].get<double>(),
        actions[i]["moved_entropy"].get<double>() - actions[i]["expected_entropy"].get<double>(),
        1e-9);
    EXPECT_GE(actions[i]["expected_entropy"].get<double>(), 0);
    if (i > 0) {
      EXPECT_GE(actions[i - 1]["utility"], actions[i]["utility"]) << i;
    }
  }

  const std::string belief_path = dir_ + "/belief.json";
  WriteFile(belief_path, belief->body);
  auto cli = RunSemloc({"plan", "--map", SourcePath("data/maps/mrclam.json"), "--belief",
                        belief_path, "--format", "json"});
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  json rows = json::parse(cli.out);
  ASSERT_EQ(rows.size(), actions.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(actions[i]["action"], rows[i]["action"]) << i;
    for (const char* k : {"expected_entropy", "information_gain", "cost", "utility"})
      EXPECT_NEAR(actions[i][k].get<double>(), rows[i][k].get<double>(), 1e-12) << i << " " << k;
    EXPECT_EQ(actions[i]["outcomes"], rows[i]["outcomes"]) << i;
    EXPECT_EQ(actions[i]["likely_observation"], rows[i]["likely_observation"]) << i;
  }
  // The recommendation is the CLI's too (its recommended row), and without
  // routes it is eq 20's best.
  const json& recommended = p["recommended"];
  int marked = 0;
  for (const json& row : rows) {
    if (row["recommended"].get<int>() != 1) continue;
    ++marked;
    EXPECT_EQ(row["action"], recommended["action"]);
    EXPECT_EQ(row["route"].get<std::string>().empty(), recommended["by"] == "eq20");
  }
  EXPECT_EQ(marked, 1);
  if (recommended["by"] == "route") {
    ASSERT_TRUE(recommended["route"].is_array());
    EXPECT_EQ(recommended["route"][0], recommended["action"]);
    EXPECT_EQ(recommended["hypotheses"].size(), 2u);
  } else {
    EXPECT_EQ(recommended["by"], "eq20");
    EXPECT_EQ(recommended["action"], actions[0]["action"]);
  }
  json greedy = Json(Post("/plan", R"j({"routes": false})j", {}));
  EXPECT_EQ(greedy["recommended"]["by"], "eq20");
  EXPECT_EQ(greedy["recommended"]["action"], actions[0]["action"]);
  // "viewed" (`semloc plan --viewed`): no turn to a view already taken.
  std::string best_turn;
  for (const json& a : actions)
    if (best_turn.empty() && a["action"].get<std::string>().rfind("turn_", 0) == 0)
      best_turn = a["action"];
  ASSERT_FALSE(best_turn.empty());
  json seen = Json(
      Post("/plan", R"j({"routes": false, "blocked": true, "viewed": [")j" + best_turn + R"j("]})j",
           {}));
  const std::string after = seen["recommended"]["action"];
  EXPECT_NE(after, best_turn);
  EXPECT_EQ(after.rfind("turn_", 0), 0u) << after;  // blocked: no forward move
  for (const char* bad :
       {R"j({"routes": 1})j", R"j({"route_depth": 9})j", R"j({"route_max_ratio": 1})j",
        R"j({"blocked": "yes"})j", R"j({"viewed": "turn_left"})j", R"j({"viewed": [3]})j",
        R"j({"viewed": ["forward_1"]})j"}) {
    auto reply = Post("/plan", bad, {});
    EXPECT_EQ(reply->status, 400) << bad;
    EXPECT_EQ(Json(reply)["error"], "bad_field") << bad;
  }
  auto typo = Json(Post("/plan", R"j({"viewed": ["turn_lft"]})j", {}));
  EXPECT_NE(typo["detail"].get<std::string>().find("did you mean 'turn_left'"), std::string::npos)
      << typo.dump();

  // false_positives absent: the map camera's rate, and mrclam.json states
  // none, so the default 0.05; given, it replaces it.
  json same = Json(Post("/plan", R"j({"false_positives": 0.05})j", {}));
  json more = Json(Post("/plan", R"j({"false_positives": 2})j", {}));
  ASSERT_EQ(same["actions"].size(), actions.size());
  for (size_t i = 0; i < actions.size(); ++i)
    EXPECT_EQ(same["actions"][i]["expected_entropy"], actions[i]["expected_entropy"]) << i;
  bool changed = false;
  for (const json& a : more["actions"])
    for (const json& b : actions)
      if (a["action"] == b["action"] && a["expected_entropy"] != b["expected_entropy"])
        changed = true;
  EXPECT_TRUE(changed);

  // Options: K = 1 leaves one forward action; `actions` keeps the ranks of
  // the full ranking; `limit` cuts the list.
  json one = Json(Post("/plan", R"j({"max_forward": 1, "turn_cost": 0.2})j", {}));
  ASSERT_EQ(one["actions"].size(), 8u);
  for (const json& a : one["actions"]) {
    EXPECT_NE(a["action"], "forward_2");
    if (a["kind"] == "turn") {
      EXPECT_DOUBLE_EQ(a["cost"].get<double>(), 0.2);
    }
  }
  std::string last = actions.back()["action"], first = actions.front()["action"];
  json some = Json(Post("/plan", json{{"actions", {last, first}}}.dump(), {}));
  ASSERT_EQ(some["actions"].size(), 2u);
  EXPECT_EQ(some["actions"][0]["action"], first);
  EXPECT_EQ(some["actions"][0]["rank"], 1);
  EXPECT_EQ(some["actions"][1]["action"], last);
  EXPECT_EQ(some["actions"][1]["rank"], 10);
  EXPECT_EQ(Json(Post("/plan", R"j({"limit": 3})j", {}))["actions"].size(), 3u);
  // forward_mode: corridor moves (plan/actions.h) rank every action too, and
  // some forward action scores otherwise than it does driving straight.
  json corridor = Json(Post("/plan", R"j({"forward_mode": "corridor"})j", {}));
  ASSERT_EQ(corridor["actions"].size(), actions.size());
  bool forward_changed = false;
  for (const json& a : corridor["actions"])
    for (const json& b : actions)
      if (a["action"] == b["action"] && a["kind"] == "forward" &&
          a["expected_entropy"] != b["expected_entropy"])
        forward_changed = true;
  EXPECT_TRUE(forward_changed);
}

TEST_F(ServerTest, PlanRefusesBadOptionsWithTheirPath) {
  Start();
  std::map<std::string, std::string> cases = {
      {R"j({"max_forward": 0})j", "max_forward"},
      {R"j({"p_symbol": -0.1})j", "p_symbol"},
      {R"j({"actions": ["forward_1", "turn_lft"]})j", "actions[1]"},
      {R"j({"max_steps": 3})j", "max_steps"},
      {R"j({"forward_mode": "diagonal"})j", "forward_mode"},
      {R"j({"forward_mode": 1})j", "forward_mode"},
  };
  for (const auto& [body, path] : cases) {
    auto r = Post("/plan", body, {});
    ASSERT_EQ(r->status, 400) << body;
    EXPECT_EQ(Json(r)["path"], path) << r->body;
  }
  auto typo = Json(Post("/plan", R"j({"actions": ["turn_lft"]})j", {}));
  EXPECT_NE(typo["detail"].get<std::string>().find("did you mean 'turn_left'"), std::string::npos)
      << typo.dump();
  auto unknown = Json(Post("/plan", R"j({"max_steps": 3})j", {}));
  EXPECT_NE(unknown["detail"].get<std::string>().find("max_forward"), std::string::npos)
      << unknown.dump();
}

// Plans read a snapshot of the belief taken under the localizer's lock, so
// they may run while frames stream in: every plan answers, and the belief it
// reports is one the frames produced (its frame count only grows).
TEST_F(ServerTest, PlansRunWhileFramesStream) {
  Start();
  std::vector<std::string> lines = LogLines(30);
  auto frames = std::async(std::launch::async, [&] {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(10, 0);
    int ok = 0;
    for (const std::string& line : lines)
      ok += c.Post("/frames", kAuth, line, "application/json")->status == 200;
    return ok;
  });
  httplib::Client c("127.0.0.1", server_->port());
  c.set_read_timeout(10, 0);
  int last_frames = -1, plans = 0;
  while (frames.wait_for(std::chrono::seconds(0)) != std::future_status::ready || plans < 3) {
    auto r = c.Post("/plan", R"j({"limit": 1})j", "application/json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    json p = json::parse(r->body);
    int n = p["belief"]["frames"];
    EXPECT_GE(n, last_frames);
    EXPECT_LE(n, 30);
    EXPECT_EQ(p["actions"].size(), 1u);
    last_frames = n;
    plans++;
  }
  EXPECT_EQ(frames.get(), 30);
}

// Every path and method schema/openapi.json documents is served (not 404 or
// 405), and there are as many documented operations as routes.
TEST_F(ServerTest, OpenApiDocumentsEveryEndpoint) {
  Start();
  std::ifstream in(SourcePath("schema/openapi.json"));
  json api = json::parse(in);
  int operations = 0;
  for (const auto& [path, methods] : api["paths"].items()) {
    for (const auto& [method, spec] : methods.items()) {
      httplib::Result r = [&, m = method, p = path] {
        if (m == "get") return client_->Get(p.c_str(), kAuth);
        if (m == "delete") return client_->Delete(p.c_str(), kAuth, "{}", "application/json");
        return client_->Post(p.c_str(), kAuth, "{}", "application/json");
      }();
      ASSERT_TRUE(r) << method << " " << path;
      EXPECT_NE(r->status, 404) << method << " " << path;
      EXPECT_NE(r->status, 405) << method << " " << path;
      operations++;
    }
  }
  EXPECT_TRUE(api["paths"].contains("/plan"));
  // As many as the server has routes: health, version, metrics, query, explain,
  // facts (POST, DELETE), frames, belief, reset, plan.
  EXPECT_EQ(operations, 11);
}

// A write while another process holds the KB file locked (a `kb load` in
// progress) is a 503 kb_locked with Retry-After, not a bad fact or a 500 with
// SQLite's text; once the lock is gone the same request succeeds.
TEST_F(ServerTest, AWriteWhileAnotherProcessHoldsTheKbLockedIsA503) {
  Start(TestOptions(kb_path_));
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(kb_path_.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  const std::string fact = R"j({"facts": [{"relation": "edge", "args": ["p", "q"]}]})j";
  // While the write waits for the lock, a query does not wait behind it.
  auto waiting = std::async(std::launch::async, [&] {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(20, 0);
    auto r = c.Post("/facts", kAuth, fact, "application/json");
    return r ? r->status : -1;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto w0 = std::chrono::steady_clock::now();
  auto during = Post("/query", json{{"q", "edge(a, Y)"}}.dump());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count(), 2.0);
  EXPECT_EQ(during->status, 200) << during->body;
  EXPECT_EQ(waiting.get(), 503);
  auto locked = Post("/facts", fact);
  EXPECT_EQ(locked->status, 503) << locked->body;
  EXPECT_EQ(Json(locked)["error"], "kb_locked") << locked->body;
  EXPECT_NE(locked->body.find("locked by another process"), std::string::npos) << locked->body;
  EXPECT_EQ(locked->get_header_value("Retry-After"), "1");
  // A query meanwhile answers at once, from the facts last read.
  const auto q0 = std::chrono::steady_clock::now();
  auto query = Post("/query", json{{"q", "edge(a, Y)"}}.dump());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - q0).count(), 2.0);
  EXPECT_EQ(query->status, 200) << query->body;
  EXPECT_EQ(Json(query)["count"], 1) << query->body;
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  auto written = Post("/facts", fact);
  EXPECT_EQ(written->status, 200) << written->body;
  EXPECT_EQ(Json(written)["added"], 1) << written->body;
}

// `semloc kb load` while the service runs: the next request sees the other
// process's facts (queries, derived relations, the facts gauge), and the
// service's own writes apply to the file as it now is.
TEST_F(ServerTest, FactsAnotherProcessWritesAreSeenByTheNextRequest) {
  Start(TestOptions(kb_path_));
  auto facts_gauge = [&] {
    const std::string metrics = client_->Get("/metrics")->body;
    const size_t at = metrics.find("\nsemloc_facts ");
    return at == std::string::npos ? -1L : std::stol(metrics.substr(at + 14));
  };
  const long facts_before = facts_gauge();
  const std::string query = json{{"q", "edge(p, Y)"}}.dump();
  EXPECT_EQ(Json(Post("/query", query))["count"], 0);
  {
    auto other = rules::KnowledgeBase::Open(kb_path_);
    EXPECT_EQ(other->Assert(R"j({"relation": "edge", "args": ["p", "q"]})j"), 1u);
  }
  // A write the service refuses still takes the other's facts in.
  auto bad = Post("/facts", R"j({"facts": [{"relation": "edge", "args": [1, 2]}]})j");
  EXPECT_EQ(bad->status, 400) << bad->body;
  EXPECT_EQ(facts_gauge(), facts_before + 1);
  json seen = Json(Post("/query", query));
  EXPECT_EQ(seen["count"], 1) << seen.dump();
  json derived = Json(Post("/query", json{{"q", "path(p, Y)"}}.dump()));
  EXPECT_EQ(derived["count"], 1) << derived.dump();
  EXPECT_EQ(facts_gauge(), facts_before + 1);
  auto retracted =
      client_->Delete("/facts", kAuth, R"j({"facts": [{"relation": "edge", "args": ["p", "q"]}]})j",
                      "application/json");
  EXPECT_EQ(Json(retracted)["removed"], 1) << retracted->body;
  EXPECT_EQ(Json(Post("/query", query))["count"], 0);
}

// A slow query holds a query reader, not the server: /health still answers
// at once, and two slow queries run side by side.
TEST_F(ServerTest, SlowQueriesRunInParallelAndDoNotBlockHealth) {
  ServerOptions o = TestOptions(kb_path_);
  o.query_timeout = 1.0;
  o.max_tuples = 100'000'000;
  Start(o);
  const std::string slow = R"j({"q": "n(A), n(B), n(C), n(D), n(E), A + B + C + D + E < 0"})j";
  auto run = [&] {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(20, 0);
    auto r = c.Post("/query", slow, "application/json");
    return r ? std::pair(r->status, r->body) : std::pair(-1, std::string());
  };
  auto start = std::chrono::steady_clock::now();
  auto a = std::async(std::launch::async, run);
  auto b = std::async(std::launch::async, run);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto h0 = std::chrono::steady_clock::now();
  auto h = client_->Get("/health");
  double health_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - h0).count();
  EXPECT_EQ(h->status, 200);
  EXPECT_LT(health_s, 0.5);
  EXPECT_EQ(a.wait_for(std::chrono::seconds(0)), std::future_status::timeout)
      << "the slow query finished before /health was asked";
  const auto [a_status, a_body] = a.get();
  EXPECT_EQ(a_status, 422);
  // The limit is named by the server's option, not the CLI's --timeout.
  EXPECT_NE(a_body.find("(--query-timeout)"), std::string::npos) << a_body;
  EXPECT_EQ(b.get().first, 422);
  double both = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Serialized they would take 2 timeouts.
  EXPECT_LT(both, 1.9);
}

// /explain is held to the server's query limits (it evaluated the stored
// rules with the defaults, 60 s and 10M tuples, whatever --max-tuples said).
TEST_F(ServerTest, ExplainIsHeldToTheQueryLimits) {
  WriteFile(dir_ + "/cube.dl",
            ".decl cube(a: number, b: number, c: number)\n"
            "cube(A, B, C) :- n(A), n(B), n(C).\n");
  auto load = RunSemloc({"kb", "load", "--kb", kb_path_, dir_ + "/cube.dl"});
  ASSERT_EQ(load.exit_code, 0) << load.err;
  ServerOptions o = TestOptions(kb_path_);
  o.max_tuples = 10'000;  // the cube of 100 n facts is 1,000,000
  Start(o);
  httplib::Result r = client_->Get("/explain?fact=n(1)");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422) << r->body;
}

TEST_F(ServerTest, StopFinishesRequestsInFlight) {
  ServerOptions o = TestOptions(kb_path_);
  o.query_timeout = 0.8;
  o.max_tuples = 100'000'000;
  Start(o);
  auto slow = std::async(std::launch::async, [&] {
    httplib::Client c("127.0.0.1", server_->port());
    auto r = c.Post("/query", R"j({"q": "n(A), n(B), n(C), n(D), n(E), A + B + C + D + E < 0"})j",
                    "application/json");
    return r ? r->status : -1;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  server_->Stop();
  EXPECT_EQ(slow.get(), 422);  // answered, not cut off
  httplib::Client late("127.0.0.1", server_->port());
  late.set_connection_timeout(1, 0);
  EXPECT_FALSE(late.Get("/health"));
}

}  // namespace
}  // namespace semloc::service

#include "service/server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "common/error.h"
#include "common/text.h"
#include "contextmap/checked_map.h"
#include "contextmap/contextual_map.h"
#include "filter/plausibility_filter.h"
#include "localize/belief_file.h"
#include "log/detection_log.h"
#include "map/map.h"
#include "plan/planner.h"
#include "plan/route_planner.h"
#include "service/localizer_session.h"
#include "service/metrics.h"
#include "service/request.h"
#include "service/shared_knowledge_base.h"

#ifndef SEMLOC_VERSION
#define SEMLOC_VERSION "unknown"
#endif

namespace semloc::service {
namespace {

using nlohmann::json;

struct Reply {
  int status = 200;
  json body;
  std::string text;  // used instead of body when content_type is not JSON
  std::string content_type = "application/json";
};

using Handler = std::function<Reply(const httplib::Request&)>;

struct Route {
  std::string method;
  std::string path;
  bool changes_state = false;
  Handler handler;
};

// The JSON of an error reply (the one shape every error has).
json ErrorJson(const std::string& code, const std::string& detail, std::optional<int> line,
               const std::string& path = "") {
  json j = {{"error", code}, {"detail", detail}, {"line", line ? json(*line) : json(nullptr)}};
  if (!path.empty()) j["path"] = path;
  return j;
}

// The error code word of a status httplib produced itself.
std::string CodeOfStatus(int status) {
  switch (status) {
    case 400:
      return "bad_request";
    case 404:
      return "not_found";
    case 405:
      return "method_not_allowed";
    case 408:
      return "timeout";
    case 411:
      return "length_required";
    case 413:
      return "body_too_large";
    case 414:
      return "uri_too_long";
    case 416:
      return "bad_range";
    default:
      return status >= 500 ? "internal" : "bad_request";
  }
}

// "file:12: ..." or "file:12:3: ..." -> 12 (the line of an error message).
std::optional<int> LineOf(const std::string& message) {
  static const std::regex kLine(R"(^[^\s:]*:(\d+)(:\d+)?: )");
  std::smatch m;
  std::string head = message.substr(0, 200);
  if (std::regex_search(head, m, kLine)) return std::stoi(m[1].str());
  return std::nullopt;
}

// Time-independent comparison, so a wrong token's prefix is not learnable.
bool SameToken(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

}  // namespace

// What POST /plan needs besides the belief: the contextual map's node
// contexts (rules/context.dl) read into an observation predictor, and a
// planner with the default options (`semloc plan`'s). Immutable once built;
// plans run on many threads (plan/planner.h).
struct PlanContext {
  std::unique_ptr<contextmap::ContextualMap> context_map;
  std::unique_ptr<plan::ObservationPredictor> predictor;
  std::unique_ptr<plan::Planner> default_planner;
};

struct Server::Impl {
  ServerOptions options;
  std::unique_ptr<map::Map> map;
  std::unique_ptr<SharedKnowledgeBase> kb;
  std::mutex session_mu;  // frames, resets and belief snapshots, one at a time
  std::unique_ptr<LocalizerSession> session;
  std::unique_ptr<PlanContext> planning;
  Metrics metrics;
  std::atomic<int> in_flight{0};
  std::atomic<uint64_t> frames_total{0}, accepted_total{0}, rejected_total{0};
  std::atomic<size_t> particles{0};
  std::atomic<double> entropy{0};
  std::vector<Route> routes;
  httplib::Server http;
  socket_t listen_socket = -1;

  std::mutex stop_mu;
  std::condition_variable stop_cv;
  bool stop_requested = false;
  bool run_done = false;

  explicit Impl(ServerOptions o);
  void AddRoutes();
  void Dispatch(const httplib::Request& req, httplib::Response& res);
  void Authorize(const httplib::Request& req) const;
  json Body(const httplib::Request& req, bool required) const;
  void RequireKb() const;
  void RequireLocalizer() const;
  void NoteBelief();
  plan::PlannerOptions PlanDefaults() const;

  Reply Health(const httplib::Request&);
  Reply Version(const httplib::Request&);
  Reply MetricsText(const httplib::Request&);
  Reply Query(const httplib::Request&);
  Reply Explain(const httplib::Request&);
  rules::EngineOptions QueryLimits() const;
  Reply Facts(const httplib::Request&, bool retract);
  Reply Frames(const httplib::Request&);
  Reply Belief(const httplib::Request&);
  Reply Reset(const httplib::Request&);
  Reply Plan(const httplib::Request&);
};

Server::Impl::Impl(ServerOptions o) : options(std::move(o)) {
  if (options.max_body_bytes < kMinMaxBodyBytes)
    ThrowInput("--max-body must be at least " + std::to_string(kMinMaxBodyBytes) + " bytes");
  if (options.threads < kMinThreads)
    ThrowInput("--threads must be at least " + std::to_string(kMinThreads));
  if (options.keep_alive_timeout < kMinKeepAliveSeconds ||
      options.keep_alive_timeout > kMaxKeepAliveSeconds)
    ThrowInput("--keep-alive-timeout must be " + std::to_string(kMinKeepAliveSeconds) + ".." +
               std::to_string(kMaxKeepAliveSeconds) + " seconds");
  if (options.json_depth < 2) ThrowInput("the JSON depth limit must be at least 2");
  if (!(options.query_timeout > 0)) ThrowInput("--query-timeout must be > 0 seconds");
  if (!options.map_path.empty()) {
    map = std::make_unique<map::Map>(map::LoadMap(options.map_path));
    // Built at start, so that a rule error stops `semloc serve` (exit 2)
    // instead of failing every POST /plan; its ontology part checks the map
    // as every command does (contextmap/checked_map.h).
    planning = std::make_unique<PlanContext>();
    planning->context_map = contextmap::ContextualMap::Build(
        *map, options.rules_dir.empty() ? contextmap::DefaultRulesDir() : options.rules_dir);
    contextmap::ThrowIfProblems(*map, contextmap::OntologyProblems(*map, *planning->context_map));
    std::unique_ptr<filter::DetectionFilter> detection_filter;
    if (!options.no_filter) {
      filter::PlausibilityFilter::Options fo;
      fo.rules_dir = options.rules_dir;
      detection_filter = std::make_unique<filter::PlausibilityFilter>(*map, fo);
    }
    session =
        std::make_unique<LocalizerSession>(*map, options.localizer, std::move(detection_filter));
    NoteBelief();
    planning->predictor = std::make_unique<plan::ObservationPredictor>(*planning->context_map);
    planning->default_planner =
        std::make_unique<plan::Planner>(*planning->predictor, PlanDefaults());
  }
  // After the map, so that a bad map is reported as by every command that
  // takes one (before their other files).
  if (!options.kb_path.empty())
    kb = std::make_unique<SharedKnowledgeBase>(options.kb_path, options.query_readers);
  AddRoutes();

  int threads = options.threads;
  http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  http.set_payload_max_length(options.max_body_bytes);
  http.set_keep_alive_max_count(1000);
  http.set_keep_alive_timeout(options.keep_alive_timeout);
  http.set_tcp_nodelay(true);
  // Remember the listening socket: Bind() raises its backlog.
  // SO_REUSEADDR only (a restart may bind while the old socket is in
  // TIME_WAIT), not httplib's default SO_REUSEPORT: with it a second
  // `semloc serve` on the same port started too, and the kernel split the
  // requests between two servers with two knowledge bases.
  http.set_socket_options([this](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const void*>(&yes), sizeof(yes));
    listen_socket = sock;
  });
  // httplib caps a body by its Content-Length only: a chunked one was read
  // whole whatever --max-body said (400 MiB: 1.3 GB of memory). A request
  // without a length is refused before its body is read (411, which RFC 9110
  // allows), and the connection closed, since the unread body would
  // otherwise be taken for the next request.
  http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!req.has_header("Transfer-Encoding")) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 411;
    res.set_header("Connection", "close");
    res.set_content(ErrorJson(CodeOfStatus(411),
                              "send the body with a Content-Length (chunked transfer encoding "
                              "is not accepted; the limit is " +
                                  std::to_string(options.max_body_bytes) + " bytes)",
                              std::nullopt)
                            .dump() +
                        "\n",
                    "application/json");
    metrics.Record("(transport)", 411, 0);
    return httplib::Server::HandlerResponse::Handled;
  });
  auto dispatch = [this](const httplib::Request& req, httplib::Response& res) {
    Dispatch(req, res);
  };
  // Every method and path goes to Dispatch, which knows 404 from 405.
  http.Get(".*", dispatch);
  http.Post(".*", dispatch);
  http.Put(".*", dispatch);
  http.Patch(".*", dispatch);
  http.Delete(".*", dispatch);
  http.Options(".*", dispatch);
  // Errors httplib answers itself (413 before the body is read, a bad
  // request line): give them the same JSON shape.
  http.set_error_handler([this](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    std::string detail = res.status == 413 ? "the request body exceeds the limit of " +
                                                 std::to_string(options.max_body_bytes) + " bytes"
                                           : "the request could not be handled (HTTP " +
                                                 std::to_string(res.status) + ")";
    res.set_content(ErrorJson(CodeOfStatus(res.status), detail, std::nullopt).dump() + "\n",
                    "application/json");
    metrics.Record("(transport)", res.status, 0);
  });
  http.set_exception_handler(
      [this](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        res.status = 500;
        res.set_content(ErrorJson("internal", "internal error", std::nullopt).dump() + "\n",
                        "application/json");
        metrics.Record("(transport)", 500, 0);
      });
}

void Server::Impl::NoteBelief() {
  particles = session->filter().particles().size();
  entropy = session->filter().Entropy();
}

// `semloc plan`'s defaults, planning for this server's filter: missed
// sightings are evidence exactly when the localizer uses negative information,
// and the particles move with the filter's odometry noise.
plan::PlannerOptions Server::Impl::PlanDefaults() const {
  plan::PlannerOptions po;
  po.confusion.negative_information = options.localizer.measurement.negative_information;
  po.motion_noise = options.localizer.filter.odometry;
  return po;
}

void Server::Impl::AddRoutes() {
  auto add = [this](std::string method, std::string path, bool changes, Handler h) {
    routes.push_back({std::move(method), std::move(path), changes, std::move(h)});
  };
  using R = const httplib::Request&;
  add("GET", "/health", false, [this](R r) { return Health(r); });
  add("GET", "/version", false, [this](R r) { return Version(r); });
  add("GET", "/metrics", false, [this](R r) { return MetricsText(r); });
  add("POST", "/query", false, [this](R r) { return Query(r); });
  add("GET", "/explain", false, [this](R r) { return Explain(r); });
  add("POST", "/facts", true, [this](R r) { return Facts(r, false); });
  add("DELETE", "/facts", true, [this](R r) { return Facts(r, true); });
  add("POST", "/frames", true, [this](R r) { return Frames(r); });
  add("GET", "/belief", false, [this](R r) { return Belief(r); });
  add("POST", "/reset", true, [this](R r) { return Reset(r); });
  add("POST", "/plan", false, [this](R r) { return Plan(r); });
}

void Server::Impl::Authorize(const httplib::Request& req) const {
  if (!options.token) {
    if (options.allow_unauthenticated) return;
    throw RequestError(403, "writes_refused",
                       "state-changing requests are refused: start the server with --token-file "
                       "FILE (clients send \"Authorization: Bearer <token>\") or "
                       "--allow-unauthenticated");
  }
  std::string header = req.get_header_value("Authorization");
  const std::string prefix = "Bearer ";
  if (header.rfind(prefix, 0) != 0 || !SameToken(header.substr(prefix.size()), *options.token))
    throw RequestError(401, "unauthorized",
                       "this request changes state: send \"Authorization: Bearer <token>\" with "
                       "the server's token");
}

json Server::Impl::Body(const httplib::Request& req, bool required) const {
  if (req.body.empty() && !required) return json::object();
  std::string type = req.get_header_value("Content-Type");
  std::string media = type.substr(0, type.find(';'));
  while (!media.empty() && media.back() == ' ') media.pop_back();
  for (char& c : media) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (media != "application/json")
    throw RequestError(415, "unsupported_media_type",
                       "the body must be JSON sent with \"Content-Type: application/json\"" +
                           std::string(type.empty() ? "" : ", not \"" + type + "\""));
  return ParseJsonBody(req.body, options.json_depth);
}

void Server::Impl::RequireKb() const {
  if (!kb)
    throw RequestError(503, "not_configured", "the server was started without a knowledge base");
}

void Server::Impl::RequireLocalizer() const {
  if (!session) throw RequestError(503, "not_configured", "the server was started without a map");
}

void Server::Impl::Dispatch(const httplib::Request& req, httplib::Response& res) {
  auto start = std::chrono::steady_clock::now();
  in_flight++;
  std::string endpoint = "(unknown)";
  Reply reply;
  try {
    std::string method = req.method == "HEAD" ? "GET" : req.method;
    const Route* route = nullptr;
    std::string allowed;
    for (const Route& r : routes) {
      if (r.path != req.path) continue;
      allowed += (allowed.empty() ? "" : ", ") + r.method;
      if (r.method == method) route = &r;
    }
    if (!route && allowed.empty()) {
      std::vector<std::string> paths;
      for (const Route& r : routes) paths.push_back(r.path);
      std::string path = IsValidUtf8(req.path) ? req.path : "(not UTF-8)";
      throw RequestError(
          404, "not_found",
          "no endpoint " + path + DidYouMean(req.path, paths) + "; see schema/openapi.json");
    }
    if (!route) {
      res.set_header("Allow", allowed);
      throw RequestError(405, "method_not_allowed",
                         req.path + " accepts " + allowed + ", not " + req.method);
    }
    endpoint = route->method + " " + route->path;
    if (route->changes_state) Authorize(req);
    reply = route->handler(req);
  } catch (const RequestError& e) {
    reply.status = e.status();
    reply.body = ErrorJson(e.code(), e.what(), e.line(), e.path());
    if (e.status() == 401) res.set_header("WWW-Authenticate", "Bearer");
  } catch (const BusyError& e) {
    reply.status = 503;
    reply.body = ErrorJson("kb_locked", e.what(), std::nullopt);
    res.set_header("Retry-After", "1");
  } catch (const Error& e) {
    switch (e.kind()) {
      case Error::Kind::kInput:
        reply.status = 400;
        reply.body = ErrorJson("bad_input", e.what(), LineOf(e.what()));
        break;
      case Error::Kind::kLimit:
        reply.status = 422;
        reply.body = ErrorJson("limit_exceeded", e.what(), std::nullopt);
        break;
      case Error::Kind::kRuntime:
        reply.status = 500;
        reply.body = ErrorJson("internal", e.what(), std::nullopt);
        break;
    }
  } catch (const std::bad_alloc&) {
    reply.status = 503;
    reply.body =
        ErrorJson("out_of_memory", "the server ran out of memory for this request", std::nullopt);
  } catch (const std::exception& e) {
    reply.status = 500;
    reply.body = ErrorJson("internal", std::string("internal error: ") + e.what(), std::nullopt);
  }
  res.status = reply.status;
  if (reply.content_type == "application/json") {
    // Replace, never throw, on bytes that are not UTF-8 (echoed input).
    res.set_content(reply.body.dump(-1, ' ', false, json::error_handler_t::replace) + "\n",
                    "application/json");
  } else {
    res.set_content(reply.text, reply.content_type.c_str());
  }
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  metrics.Record(endpoint, reply.status, seconds);
  in_flight--;
}

namespace {

// POST /plan's "recommended": the action to take and why (docs/service.md).
json RecommendationJson(const plan::Recommendation& r) {
  json out = {{"action", r.action}, {"by", r.route ? "route" : "eq20"}};
  if (!r.route) return out;
  json route = json::array(), hypotheses = json::array();
  for (const plan::Action& a : r.route->route) route.push_back(a.name);
  for (int k = 0; k < 2; ++k) {
    const Pose2& p = r.route->hypothesis_pose[k];
    hypotheses.push_back(
        {{"weight", r.route->hypothesis_weight[k]}, {"x", p.x}, {"y", p.y}, {"theta", p.theta}});
  }
  out["route"] = std::move(route);
  out["route_score"] = r.route->score;
  out["hypotheses"] = std::move(hypotheses);
  return out;
}

// Query-string parameters: only `names` are known (400 with did-you-mean).
void CheckParams(const httplib::Request& req, const std::vector<std::string>& names) {
  for (const auto& [key, value] : req.params) {
    if (!IsValidUtf8(key) || !IsValidUtf8(value))
      throw RequestError(400, "bad_field", "query parameters must be UTF-8", "query");
    bool known = false;
    for (const std::string& n : names) known = known || n == key;
    if (!known) {
      std::string expected;
      for (const std::string& n : names) expected += (expected.empty() ? "" : ", ") + n;
      ThrowBadField("query." + key, "unknown parameter" + DidYouMean(key, names) +
                                        (names.empty() ? " (this endpoint takes none)"
                                                       : " (expected " + expected + ")"));
    }
    if (req.params.count(key) > 1) ThrowBadField("query." + key, "given more than once");
  }
}

int64_t IntParam(const httplib::Request& req, const std::string& name, int64_t fallback, int64_t lo,
                 int64_t hi) {
  if (!req.has_param(name)) return fallback;
  std::string v = req.get_param_value(name);
  size_t used = 0;
  int64_t i = 0;
  try {
    i = std::stoll(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty() || i < lo || i > hi)
    ThrowBadField("query." + name,
                  "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return i;
}

}  // namespace

Reply Server::Impl::Health(const httplib::Request& req) {
  CheckParams(req, {});
  return {200, {{"status", "ok"}}, "", "application/json"};
}

Reply Server::Impl::Version(const httplib::Request& req) {
  CheckParams(req, {});
  return {200,
          {{"name", "semloc"},
           {"version", SEMLOC_VERSION},
           {"api", 1},
           {"httplib", CPPHTTPLIB_VERSION},
           {"map", map ? json(map->name) : json(nullptr)},
           {"kb", kb ? json(kb->path()) : json(nullptr)}},
          "",
          "application/json"};
}

Reply Server::Impl::MetricsText(const httplib::Request& req) {
  CheckParams(req, {});
  std::vector<Gauge> gauges = {
      {"semloc_requests_in_flight", "Requests being handled.", double(in_flight.load()), false},
      {"semloc_facts", "Facts stored in the knowledge base.", kb ? double(kb->facts()) : 0, false},
      {"semloc_kb_writes_total", "Fact writes that changed the knowledge base.",
       kb ? double(kb->writes()) : 0, true},
      {"semloc_particles", "Particles of the localizer's belief.", double(particles.load()), false},
      {"semloc_belief_entropy_nats", "Entropy of the belief (eq 15).", entropy.load(), false},
      {"semloc_frames_total", "Frames processed.", double(frames_total.load()), true},
      {"semloc_detections_accepted_total", "Detections the plausibility filter accepted.",
       double(accepted_total.load()), true},
      {"semloc_detections_rejected_total", "Detections the plausibility filter rejected.",
       double(rejected_total.load()), true},
  };
  Reply r;
  r.content_type = "text/plain; version=0.0.4";
  r.text = metrics.RenderPrometheus(gauges);
  return r;
}

Reply Server::Impl::Query(const httplib::Request& req) {
  CheckParams(req, {});
  json body = Body(req, true);
  FieldReader r(body, "");
  std::string q = r.RequiredString("q");
  int64_t limit = r.Integer("limit", static_cast<int64_t>(options.max_rows), 1,
                            static_cast<int64_t>(options.max_rows));
  r.Finish();
  RequireKb();
  return {200, kb->Query(q, QueryLimits(), static_cast<size_t>(limit)), "", "application/json"};
}

// One set of limits for every query and explanation: the KB caches its
// evaluation of the stored rules per set of limits, so /explain reuses the
// evaluation /query made (and is held to --query-timeout and --max-tuples).
rules::EngineOptions Server::Impl::QueryLimits() const {
  rules::EngineOptions engine;
  engine.timeout_seconds = options.query_timeout;
  engine.timeout_option = "--query-timeout";
  engine.max_iterations_option.clear();  // serve has none
  engine.max_tuples = options.max_tuples;
  return engine;
}

Reply Server::Impl::Explain(const httplib::Request& req) {
  CheckParams(req, {"fact", "depth", "limit"});
  if (!req.has_param("fact"))
    ThrowBadField("query.fact", "missing (required), e.g. ?fact=near(o2,robot)");
  std::string fact = req.get_param_value("fact");
  if (fact.empty()) ThrowBadField("query.fact", "must not be empty");
  int depth = static_cast<int>(IntParam(req, "depth", 16, 1, 64));
  size_t limit = static_cast<size_t>(IntParam(req, "limit", 10, 1, 100));
  RequireKb();
  return {200,
          {{"fact", fact}, {"proofs", kb->Explain(fact, depth, limit, QueryLimits())}},
          "",
          "application/json"};
}

Reply Server::Impl::Facts(const httplib::Request& req, bool retract) {
  CheckParams(req, {});
  json body = Body(req, true);
  FieldReader r(body, "");
  const json& facts = r.Required("facts");
  r.Finish();
  if (!facts.is_array()) ThrowBadField("facts", "must be an array, got " + DescribeType(facts));
  if (facts.empty()) ThrowBadField("facts", "must hold at least one fact");
  std::string jsonl;
  for (size_t i = 0; i < facts.size(); ++i) {
    std::string path = JoinPath("facts", i);
    FieldReader f(facts[i], path);
    std::string relation = f.RequiredString("relation");
    if (!IsIdentifier(relation))
      ThrowBadField(f.PathOf("relation"),
                    "must be a relation name (letters, digits, _; not starting with a digit)");
    const json& args = f.Required("args");
    f.Finish();
    if (!args.is_array() || args.empty())
      ThrowBadField(f.PathOf("args"), "must be a non-empty array of strings and numbers");
    for (size_t k = 0; k < args.size(); ++k) {
      if (!args[k].is_string() && !args[k].is_number())
        ThrowBadField(JoinPath(f.PathOf("args"), k),
                      "must be a string (symbol) or a number, got " + DescribeType(args[k]));
    }
    jsonl += json{{"relation", relation}, {"args", args}}.dump() + "\n";
  }
  RequireKb();
  size_t n = 0;
  try {
    n = retract ? kb->Retract(jsonl) : kb->Assert(jsonl);
  } catch (const BusyError&) {
    throw;  // not the facts' fault: 503 (Dispatch)
  } catch (const Error& e) {
    if (e.kind() != Error::Kind::kInput) throw;
    // "<request>:3: ..." names the request's third fact.
    std::string what = e.what();
    std::optional<int> line = LineOf(what);
    if (line && *line >= 1 && static_cast<size_t>(*line) <= facts.size()) {
      std::string path = JoinPath("facts", static_cast<size_t>(*line - 1));
      std::string rest = what.substr(what.find(": ") + 2);
      throw RequestError(400, "bad_fact", path + ": " + rest, path);
    }
    throw RequestError(400, "bad_fact", what, "facts");
  }
  return {
      200, {{retract ? "removed" : "added", n}, {"facts", kb->facts()}}, "", "application/json"};
}

Reply Server::Impl::Frames(const httplib::Request& req) {
  CheckParams(req, {});
  json body = Body(req, true);
  RequireLocalizer();
  log::Frame frame;
  try {
    frame = log::FrameFromJson(body, "frame");
  } catch (const Error& e) {
    // "frame: detections[2].range: must be ..." -> path detections[2].range
    std::string what = e.what();
    if (what.rfind("frame: ", 0) == 0) what = what.substr(7);
    std::string path;
    size_t colon = what.find(": ");
    if (colon != std::string::npos && what.substr(0, colon).find(' ') == std::string::npos)
      path = what.substr(0, colon);
    throw RequestError(400, "bad_field", what, path);
  }
  if (!frame.extra.empty()) {
    std::string key = frame.extra.begin().key();
    ThrowBadField(key, "unknown field" + DidYouMean(key, {"t", "odom", "detections", "truth"}) +
                           " (expected t, odom, detections, truth)");
  }
  json out;
  {
    std::lock_guard lock(session_mu);
    localize::FrameOutcome step;
    try {
      step = session->Step(frame);
    } catch (const Error& e) {
      // The filter refuses a move no robot on the map can make
      // (ParticleFilter::Predict) and keeps its belief: the odom field is bad.
      const std::string what = e.what();
      if (e.kind() != Error::Kind::kInput || what.rfind("odometry increment", 0) != 0) throw;
      ThrowBadField("odom", what);
    }
    out = FrameStepJson(step);
    out["belief"] = session->Summary(step);
    NoteBelief();
    frames_total++;
    accepted_total += step.filtered.accepted.size();
    rejected_total += step.filtered.rejected.size();
  }
  return {200, std::move(out), "", "application/json"};
}

Reply Server::Impl::Belief(const httplib::Request& req) {
  CheckParams(req, {"view"});
  std::string view = req.has_param("view") ? req.get_param_value("view") : "particles";
  if (view != "particles" && view != "summary")
    ThrowBadField("query.view", "must be particles or summary");
  RequireLocalizer();
  std::lock_guard lock(session_mu);
  if (view == "summary") return {200, session->Summary(), "", "application/json"};
  return {200, localize::BeliefToJson(session->Belief()), "", "application/json"};
}

Reply Server::Impl::Reset(const httplib::Request& req) {
  CheckParams(req, {});
  json body = Body(req, false);
  FieldReader r(body, "");
  std::string init = r.OptionalString("init").value_or("global");
  const json* pose_json = r.Optional("pose");
  double sigma_xy = r.Number("sigma_xy", options.localizer.init_sigma_xy, 0, 1e6);
  double sigma_theta = r.Number("sigma_theta", options.localizer.init_sigma_theta, 0, 10);
  r.Finish();
  std::optional<Pose2> pose;
  if (init == "pose") {
    if (!pose_json) ThrowBadField("pose", "missing (required with \"init\": \"pose\")");
    FieldReader p(*pose_json, "pose");
    pose = Pose2{p.Number("x", 0, -1e9, 1e9), p.Number("y", 0, -1e9, 1e9),
                 p.Number("theta", 0, -1e3, 1e3)};
    p.Required("x"), p.Required("y"), p.Required("theta");
    p.Finish();
  } else if (init == "global") {
    if (pose_json) ThrowBadField("pose", "only with \"init\": \"pose\"");
  } else {
    ThrowBadField("init", "must be global or pose, got \"" + init + "\"");
  }
  RequireLocalizer();
  // A pose off the map would leave every particle where no frame can weigh
  // it (the map prior only scales them); say so instead of resetting to it.
  // (The loader's test for nodes and landmarks; a map built in code without
  // bounds has none to hold a pose to.)
  if (pose && map->max.x > map->min.x && map->max.y > map->min.y &&
      !map::InsideBounds(*map, pose->position())) {
    std::ostringstream what;
    what << "(" << pose->x << ", " << pose->y << ") lies outside the map's bounds "
         << map::BoundsText(*map);
    ThrowBadField("pose", what.str());
  }
  std::lock_guard lock(session_mu);
  if (pose) {
    session->InitAround(*pose, sigma_xy, sigma_theta);
  } else {
    session->InitGlobal();
  }
  NoteBelief();
  return {200, session->Summary(), "", "application/json"};
}

Reply Server::Impl::Plan(const httplib::Request& req) {
  CheckParams(req, {});
  json body = Body(req, false);
  FieldReader r(body, "");
  // The defaults are `semloc plan`'s, so that both rank a belief alike.
  plan::PlannerOptions po = PlanDefaults();
  bool custom = false;
  auto number = [&](std::string_view name, double& field, double lo, double hi) {
    if (r.Optional(name)) custom = true;
    field = r.Number(name, field, lo, hi);
  };
  if (r.Optional("max_forward")) custom = true;
  po.actions.max_forward_steps = static_cast<int>(
      r.Integer("max_forward", po.actions.max_forward_steps, 1, plan::kMaxForwardSteps));
  number("forward_cost", po.actions.forward_cost, 0, 1e6);
  number("turn_cost", po.actions.turn_cost, 0, 1e6);
  if (std::optional<std::string> mode = r.OptionalString("forward_mode")) {
    // How forward_k drives (plan/actions.h), as `semloc plan --forward-mode`;
    // it must be how the client's robot executes forward moves.
    try {
      po.actions.along_corridor = plan::ParseForwardMode(*mode);
    } catch (const Error& e) {
      ThrowBadField("forward_mode", e.what());
    }
    custom |= po.actions.along_corridor != PlanDefaults().actions.along_corridor;
  }
  number("alpha", po.alpha, 0, 1e6);
  if (r.Optional("p_detect")) {
    // Unset, the planner takes p_detect from the map's camera (as `semloc
    // plan` does without --p-detect).
    custom = true;
    po.confusion.p_detect = r.Number("p_detect", 0, 0, 1);
  }
  number("p_symbol", po.confusion.p_symbol_correct, 0, 1);
  if (r.Optional("false_positives")) {
    // Unset: the map camera's false_positive_rate when it states one.
    custom = true;
    po.confusion.p_false_positive = r.Number("false_positives", 0, 0, 100);
  }
  number("bin_xy", po.bin_xy, 1e-3, 1e3);
  double bin_theta_degrees = po.bin_theta * 180 / std::numbers::pi;
  number("bin_theta", bin_theta_degrees, 1e-3, 360);
  po.bin_theta = bin_theta_degrees * std::numbers::pi / 180;
  const json* only = r.OptionalArray("actions");
  int64_t limit = r.Integer("limit", 1000, 1, 1000);
  // The recommendation's route planner (plan/route_planner.h), as `semloc
  // plan --no-routes / --route-depth / --route-max-ratio / --blocked`.
  const bool routes = r.Boolean("routes", true);
  plan::RouteOptions ro;
  ro.depth = static_cast<int>(
      r.Integer("route_depth", ro.depth, plan::kMinRouteDepth, plan::kMaxRouteDepth));
  ro.max_ratio =
      r.Number("route_max_ratio", ro.max_ratio, plan::kMinRouteMaxRatio, plan::kMaxRouteMaxRatio);
  const bool blocked = r.Boolean("blocked", false);
  const json* viewed_turns = r.OptionalArray("viewed");
  r.Finish();
  RequireLocalizer();

  std::unique_ptr<plan::Planner> own;
  if (custom) own = std::make_unique<plan::Planner>(*planning->predictor, po);
  const plan::Planner& planner = custom ? *own : *planning->default_planner;
  std::vector<std::string> names;
  for (const plan::Action& a : planner.actions()) names.push_back(a.name);
  std::set<std::string> wanted;
  if (only) {
    if (only->empty()) ThrowBadField("actions", "must name at least one action");
    for (size_t i = 0; i < only->size(); ++i) {
      const json& name = (*only)[i];
      std::string path = JoinPath("actions", i);
      if (!name.is_string())
        ThrowBadField(path, "must be an action name, got " + DescribeType(name));
      std::string n = name.get<std::string>();
      if (std::find(names.begin(), names.end(), n) == names.end())
        ThrowBadField(path, "no action '" + n + "'" + DidYouMean(n, names) + " (the actions are " +
                                JoinStrings(names, ", ") + ")");
      wanted.insert(n);
    }
  }

  // "viewed": the turns whose view the robot has taken from this spot (`semloc
  // plan --viewed`).
  plan::ViewedSectors viewed = 0;
  for (size_t i = 0; viewed_turns && i < viewed_turns->size(); ++i) {
    const json& name = (*viewed_turns)[i];
    const std::string path = JoinPath("viewed", i);
    if (!name.is_string()) ThrowBadField(path, "must be a turn's name, got " + DescribeType(name));
    const std::string n = name.get<std::string>();
    const std::optional<int> sector = plan::TurnSector(planner.actions(), n);
    if (!sector) ThrowBadField(path, plan::NoSuchTurn(planner.actions(), n));
    viewed |= 1u << *sector;
  }

  // A snapshot of the belief under the localizer's lock (never a belief in
  // the middle of a frame's update), then the plan without the lock, so that
  // planning delays no frame and plans run in parallel.
  localize::BeliefFile belief;
  size_t frames = 0;
  {
    std::lock_guard lock(session_mu);
    belief = session->Belief();
    frames = session->frames();
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<plan::ActionScore> ranked = planner.Rank(belief.particles);
  // One route planner per plan: it holds per-frame state, and plans run in
  // parallel.
  std::optional<plan::RoutePlanner> route_planner;
  if (routes) route_planner.emplace(planner, localize::MeasurementOptions{}, ro);
  const plan::Recommendation recommended = plan::Recommend(
      ranked, route_planner ? &*route_planner : nullptr, belief.particles, blocked, viewed);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  json actions = json::array();
  for (size_t i = 0; i < ranked.size() && actions.size() < static_cast<size_t>(limit); ++i) {
    const plan::ActionScore& s = ranked[i];
    if (only && !wanted.count(s.action.name)) continue;
    actions.push_back({{"rank", i + 1},
                       {"action", s.action.name},
                       {"kind", s.action.kind == plan::Action::Kind::kForward ? "forward" : "turn"},
                       {"expected_entropy", s.expected_entropy},
                       {"information_gain", s.information_gain},
                       {"cost", s.action.cost},
                       {"utility", s.utility},
                       {"outcomes", s.outcomes},
                       {"moved_entropy", s.moved_entropy},
                       {"blocked", s.blocked_weight},
                       {"likely_observation", planner.predictor().Describe(s.likely_observation)}});
  }
  json out = {{"belief",
               {{"t", belief.t},
                {"frames", frames},
                {"particles", belief.particles.size()},
                {"entropy", planner.Entropy(belief.particles)}}},
              {"planned_ms", ms},
              {"recommended", RecommendationJson(recommended)},
              {"actions", std::move(actions)}};
  return {200, std::move(out), "", "application/json"};
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

Server::~Server() = default;

int Server::Bind() {
  const ServerOptions& o = impl_->options;
  if (o.port < 0 || o.port > 65535) ThrowInput("the port must be in 0..65535");
  int port = o.port;
  if (port == 0) {
    port = impl_->http.bind_to_any_port(o.host);
    if (port < 0) ThrowRuntime("cannot listen on " + o.host + " (any port)");
  } else if (!impl_->http.bind_to_port(o.host, port)) {
    ThrowRuntime("cannot listen on " + o.host + ":" + std::to_string(port) +
                 " (in use, or not an address of this machine)");
  }
  // httplib listens with a backlog of 5: clients that connect at once beyond
  // that wait for a SYN-ACK retransmission (1 s) and may see their first
  // request fail. listen() again on a listening socket only resizes its queue.
  if (impl_->listen_socket >= 0) ::listen(impl_->listen_socket, SOMAXCONN);
  return port;
}

void Server::Run() {
  Impl& s = *impl_;
  // httplib's stop() is a no-op until its loop runs, so a Stop() that comes
  // early is repeated by this watcher until the loop has seen it.
  std::thread watcher([&s] {
    std::unique_lock lock(s.stop_mu);
    s.stop_cv.wait(lock, [&s] { return s.stop_requested || s.run_done; });
    while (!s.run_done) {
      lock.unlock();
      s.http.stop();
      lock.lock();
      s.stop_cv.wait_for(lock, std::chrono::milliseconds(20), [&s] { return s.run_done; });
    }
  });
  s.http.listen_after_bind();
  {
    std::lock_guard lock(s.stop_mu);
    s.run_done = true;
  }
  s.stop_cv.notify_all();
  watcher.join();
}

void Server::Stop() {
  {
    std::lock_guard lock(impl_->stop_mu);
    impl_->stop_requested = true;
  }
  impl_->stop_cv.notify_all();
}

bool Server::IsLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace semloc::service

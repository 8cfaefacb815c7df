// LoadMap / ParseMap: JSON text -> validated Map. Every check names the
// offending value by its JSON path ("$.landmarks[3].x") so that a user can
// find it; JSON syntax errors carry line:col and a caret line.
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include "common/diagnostic.h"
#include "common/error.h"
#include "common/json_document.h"
#include "common/json_text.h"
#include "common/text.h"
#include "map/map.h"

namespace semloc::map {

namespace {

using nlohmann::json;
constexpr double kTolerance = 1e-6;  // metres: shorter is zero length
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Quote(const std::string& s) { return '"' + s + '"'; }

std::string Fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// One JSON object being read: remembers its path and the keys it may hold.
class Obj;

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    ThrowInput(file_ + ": " + path + ": " + what);
  }
  double Number(const json& j, const std::string& path) const {
    if (!j.is_number()) Fail(path, "expected a number, got " + JsonTypeName(j));
    double v = j.get<double>();
    if (!std::isfinite(v)) Fail(path, "expected a finite number, got " + Fmt(v));
    return v;
  }
  std::string String(const json& j, const std::string& path) const {
    if (!j.is_string()) Fail(path, "expected a string, got " + JsonTypeName(j));
    std::string s = j.get<std::string>();
    if (s.empty()) Fail(path, "must not be empty");
    return s;
  }
  const json& Array(const json& j, const std::string& path) const {
    if (!j.is_array()) Fail(path, "expected an array, got " + JsonTypeName(j));
    return j;
  }
  Vec2 Point(const json& j, const std::string& path) const {
    Array(j, path);
    if (j.size() != 2) Fail(path, "expected [x, y], got " + std::to_string(j.size()) + " values");
    return {Number(j[0], path + "[0]"), Number(j[1], path + "[1]")};
  }

 private:
  std::string file_;
};

class Obj {
 public:
  Obj(const Reader& r, const json& j, std::string path, std::vector<std::string> keys)
      : r_(r), j_(j), path_(std::move(path)) {
    if (!j.is_object()) r.Fail(path_, "expected an object, got " + JsonTypeName(j));
    for (const auto& [key, value] : j.items()) {
      (void)value;
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        r.Fail(Path(key), "unknown field" + DidYouMean(key, keys));
    }
  }
  std::string Path(const std::string& key) const { return path_ + "." + key; }
  const std::string& path() const { return path_; }
  bool Has(const std::string& key) const { return j_.contains(key) && !j_.at(key).is_null(); }
  const json& Get(const std::string& key) const {
    if (!j_.contains(key)) r_.Fail(path_, "missing required field \"" + key + "\"");
    return j_.at(key);
  }
  double Num(const std::string& key) const { return r_.Number(Get(key), Path(key)); }
  // Without a fallback the field is required.
  double Num(const std::string& key, std::optional<double> fallback) const {
    return fallback && !Has(key) ? *fallback : Num(key);
  }
  double Positive(const std::string& key, std::optional<double> fallback = {}) const {
    double v = Num(key, fallback);
    if (!(v > 0)) r_.Fail(Path(key), "must be positive, got " + Fmt(v));
    return v;
  }
  double NonNegative(const std::string& key, std::optional<double> fallback = {}) const {
    double v = Num(key, fallback);
    if (v < 0) r_.Fail(Path(key), "must not be negative, got " + Fmt(v));
    return v;
  }
  int Int(const std::string& key, int fallback) const {
    if (!Has(key)) return fallback;
    const json& v = Get(key);
    if (!v.is_number_integer() || v.get<long long>() <= 0 || v.get<long long>() > 1 << 20)
      r_.Fail(Path(key), "expected a positive integer, got " + v.dump());
    return v.get<int>();
  }
  std::string Str(const std::string& key) const { return r_.String(Get(key), Path(key)); }
  const json& Arr(const std::string& key) const { return r_.Array(Get(key), Path(key)); }

 private:
  const Reader& r_;
  const json& j_;
  std::string path_;
};

std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

const std::regex& IdPattern() {
  static const std::regex re("[A-Za-z0-9_][A-Za-z0-9_.:-]*");
  return re;
}

// A node or landmark id: a symbol of the rules' facts, so of the allowed
// characters, and not kRobotId, the robot's own symbol in them.
std::string Id(const Reader& r, const Obj& o) {
  std::string id = o.Str("id");
  if (!std::regex_match(id, IdPattern()))
    r.Fail(o.Path("id"), "id " + Quote(id) + " may hold only letters, digits and _ . : -");
  if (id == kRobotId)
    r.Fail(o.Path("id"), "id " + Quote(id) +
                             " is reserved: the frame facts name the robot itself so, as in "
                             "near(d3, robot)");
  return id;
}

std::vector<std::string> Names(const Reader& r, const json& j, const std::string& path,
                               size_t expected) {
  r.Array(j, path);
  if (j.size() != expected)
    r.Fail(path,
           "expected " + std::to_string(expected) + " names, got " + std::to_string(j.size()));
  std::vector<std::string> out;
  for (size_t i = 0; i < j.size(); ++i) {
    std::string s = r.String(j[i], Index(path, i));
    if (!IsClassLabel(s))
      r.Fail(Index(path, i), "symbol " + Quote(s) + " must be lower_snake_case");
    if (std::find(out.begin(), out.end(), s) != out.end())
      r.Fail(Index(path, i), "duplicate symbol " + Quote(s));
    out.push_back(s);
  }
  return out;
}

Camera ReadCamera(const Reader& r, const json& j, const std::string& path) {
  Obj o(r, j, path,
        {"fov", "max_range", "min_range", "mount_height", "vertical_fov", "intrinsics",
         "image_size", "distortion", "p_detect_near", "p_detect_far", "false_positive_rate"});
  Camera c;
  c.fov = o.Positive("fov", c.fov);
  if (c.fov > 2 * std::numbers::pi) r.Fail(o.Path("fov"), "must be at most 2*pi radians");
  c.max_range = o.Positive("max_range", c.max_range);
  c.min_range = o.NonNegative("min_range", c.min_range);
  if (c.min_range >= c.max_range)
    r.Fail(o.Path("min_range"), "must be below max_range (" + Fmt(c.max_range) + ")");
  c.mount_height = o.NonNegative("mount_height", c.mount_height);
  c.vertical_fov = o.Positive("vertical_fov", c.vertical_fov);
  if (c.vertical_fov >= std::numbers::pi)
    r.Fail(o.Path("vertical_fov"), "must be below pi radians");
  for (auto [key, field] :
       {std::pair{"p_detect_near", &c.p_detect_near}, std::pair{"p_detect_far", &c.p_detect_far}}) {
    *field = o.NonNegative(key, *field);
    if (*field > 1) r.Fail(o.Path(key), "must be a probability in [0, 1]");
  }
  if (o.Has("false_positive_rate"))
    // Positive: a camera stated never to err would let one false detection
    // zero the weight of the true pose (the localizer's floor is
    // proportional to it).
    c.false_positive_rate = o.Positive("false_positive_rate", 0.0);
  // The planner's p(nothing false) = exp(-rate) must not underflow; 100 a
  // frame is the service's bound on its false_positives too.
  if (c.false_positive_rate > 100)
    r.Fail(o.Path("false_positive_rate"), "must be at most 100 a frame");
  if (o.Has("intrinsics")) {
    Obj in(r, o.Get("intrinsics"), o.Path("intrinsics"), {"fx", "fy", "cx", "cy"});
    c.fx = in.Positive("fx", c.fx);
    c.fy = in.Positive("fy", c.fy);
    c.cx = in.NonNegative("cx", c.cx);
    c.cy = in.NonNegative("cy", c.cy);
  }
  if (o.Has("image_size")) {
    Obj size(r, o.Get("image_size"), o.Path("image_size"), {"width", "height"});
    c.image_width = size.Int("width", c.image_width);
    c.image_height = size.Int("height", c.image_height);
  }
  if (o.Has("distortion")) {
    const json& d = o.Arr("distortion");
    if (d.size() > 14)
      r.Fail(o.Path("distortion"),
             "at most 14 coefficients (OpenCV's model), got " + std::to_string(d.size()));
    for (size_t i = 0; i < d.size(); ++i)
      c.distortion.push_back(r.Number(d[i], Index(o.Path("distortion"), i)));
  }
  return c;
}

SymbolDefinitions ReadSymbols(const Reader& r, const json& j, const std::string& path) {
  Obj o(r, j, path, {"distance", "bearing", "relation", "relation_upper", "noise"});
  SymbolDefinitions s = DefaultSymbols();
  if (o.Has("distance")) {
    const json& arr = o.Arr("distance");
    std::string p = o.Path("distance");
    if (arr.size() < 2) r.Fail(p, "expected at least 2 distance symbols");
    s.distance.clear();
    std::set<std::string> seen;
    double lower = 0;
    for (size_t i = 0; i < arr.size(); ++i) {
      Obj d(r, arr[i], Index(p, i), {"name", "upper", "reference"});
      DistanceSymbol sym;
      sym.name = d.Str("name");
      if (!IsClassLabel(sym.name))
        r.Fail(d.Path("name"), "symbol " + Quote(sym.name) + " must be lower_snake_case");
      if (!seen.insert(sym.name).second)
        r.Fail(d.Path("name"), "duplicate symbol " + Quote(sym.name));
      bool last = i + 1 == arr.size();
      if (last) {
        if (d.Has("upper"))
          r.Fail(d.Path("upper"),
                 "the last distance symbol has no upper bound (it covers every range beyond "
                 "the previous one); remove \"upper\"");
        sym.upper = kInf;
      } else {
        sym.upper = d.Num("upper");
        if (!(sym.upper > lower))
          r.Fail(d.Path("upper"),
                 "upper bounds must increase: " + Fmt(sym.upper) + " is not above " + Fmt(lower));
      }
      sym.reference = d.Num("reference");
      if (!(sym.reference >= lower && sym.reference < sym.upper))
        r.Fail(d.Path("reference"), "reference " + Fmt(sym.reference) +
                                        " lies outside the symbol's band [" + Fmt(lower) + ", " +
                                        Fmt(sym.upper) + ")");
      lower = sym.upper;
      s.distance.push_back(sym);
    }
  }
  if (o.Has("bearing")) s.bearing = Names(r, o.Get("bearing"), o.Path("bearing"), 8);
  if (o.Has("relation_upper")) {
    const json& arr = o.Arr("relation_upper");
    if (arr.empty()) r.Fail(o.Path("relation_upper"), "expected at least one band bound");
    s.relation_upper.clear();
    for (size_t i = 0; i < arr.size(); ++i) {
      double v = r.Number(arr[i], Index(o.Path("relation_upper"), i));
      double lower = s.relation_upper.empty() ? 0 : s.relation_upper.back();
      if (!(v > lower))
        r.Fail(Index(o.Path("relation_upper"), i),
               "band bounds must increase: " + Fmt(v) + " is not above " + Fmt(lower));
      s.relation_upper.push_back(v);
    }
  }
  size_t relations = 2 * (s.relation_upper.size() + 1);
  if (o.Has("relation")) {
    s.relation = Names(r, o.Get("relation"), o.Path("relation"), relations);
  } else if (s.relation.size() != relations) {
    r.Fail(o.Path("relation_upper"), std::to_string(s.relation_upper.size()) +
                                         " band bounds need " + std::to_string(relations) +
                                         " relation symbols; give \"relation\" as well");
  }
  if (o.Has("noise")) {
    Obj n(r, o.Get("noise"), o.Path("noise"),
          {"sigma_r0", "sigma_r_per_m", "sigma_omega", "sigma_zeta"});
    s.sigma_r0 = n.Positive("sigma_r0", s.sigma_r0);
    s.sigma_r_per_m = n.NonNegative("sigma_r_per_m", s.sigma_r_per_m);
    s.sigma_omega = n.Positive("sigma_omega", s.sigma_omega);
    s.sigma_zeta = n.Positive("sigma_zeta", s.sigma_zeta);
  }
  return s;
}

void CheckInside(const Reader& r, const Map& m, Vec2 p, const std::string& path) {
  if (!InsideBounds(m, p))
    r.Fail(path, "(" + Fmt(p.x) + ", " + Fmt(p.y) + ") lies outside the bounds " + BoundsText(m));
}

}  // namespace

Map ParseMap(const std::string& text, const std::string& path) {
  json root =
      ParseJsonDocument(text, path, "the map must be one JSON object (see schema/map.schema.json)");
  Reader r(path);
  Obj top(r, root, "$",
          {"$schema", "name", "description", "bounds", "step_length", "camera", "symbols",
           "landmarks", "walls", "nodes", "edges"});
  Map m;
  m.source_path = path;
  m.name = top.Str("name");
  if (top.Has("description")) r.String(top.Get("description"), top.Path("description"));

  Obj bounds(r, top.Get("bounds"), top.Path("bounds"), {"min", "max"});
  m.min = r.Point(bounds.Get("min"), bounds.Path("min"));
  m.max = r.Point(bounds.Get("max"), bounds.Path("max"));
  if (!(m.min.x < m.max.x && m.min.y < m.max.y))
    r.Fail(bounds.Path("max"), "must be above min in both x and y");
  for (double v : {m.min.x, m.min.y, m.max.x, m.max.y})
    if (std::abs(v) > kMaxCoordinate)
      r.Fail(top.Path("bounds"), "coordinates must lie within +-" + Fmt(kMaxCoordinate) + " m");

  m.step_length = top.Positive("step_length", m.step_length);
  if (top.Has("camera")) m.camera = ReadCamera(r, top.Get("camera"), top.Path("camera"));
  m.symbols = top.Has("symbols") ? ReadSymbols(r, top.Get("symbols"), top.Path("symbols"))
                                 : DefaultSymbols();

  // Nodes first: edges refer to them, and landmark ids must not collide.
  std::map<std::string, int> node_index;
  std::vector<std::string> node_ids;
  if (top.Has("nodes")) {
    const json& arr = top.Arr("nodes");
    for (size_t i = 0; i < arr.size(); ++i) {
      Obj o(r, arr[i], Index(top.Path("nodes"), i), {"id", "x", "y"});
      Node n{Id(r, o), o.Num("x"), o.Num("y")};
      if (!node_index.emplace(n.id, static_cast<int>(i)).second)
        r.Fail(o.Path("id"), "duplicate node id " + Quote(n.id));
      CheckInside(r, m, {n.x, n.y}, o.path());
      node_ids.push_back(n.id);
      m.nodes.push_back(n);
    }
  }

  if (top.Has("landmarks")) {
    const json& arr = top.Arr("landmarks");
    std::set<std::string> ids;
    for (size_t i = 0; i < arr.size(); ++i) {
      Obj o(r, arr[i], Index(top.Path("landmarks"), i),
            {"id", "class", "x", "y", "z", "facing", "width", "height"});
      Landmark l;
      l.id = Id(r, o);
      if (!ids.insert(l.id).second) r.Fail(o.Path("id"), "duplicate landmark id " + Quote(l.id));
      if (node_index.count(l.id))
        r.Fail(o.Path("id"), "landmark id " + Quote(l.id) + " is also a node id");
      l.cls = o.Str("class");
      if (!IsClassLabel(l.cls))
        r.Fail(o.Path("class"),
               "class label " + Quote(l.cls) + " must be lower_snake_case, as in the ontology");
      l.x = o.Num("x");
      l.y = o.Num("y");
      l.z = o.NonNegative("z");
      l.has_facing = o.Has("facing");
      l.facing = l.has_facing ? NormalizeAngle(o.Num("facing")) : 0;
      l.width = o.Positive("width");
      l.height = o.Positive("height");
      CheckInside(r, m, {l.x, l.y}, o.path());
      m.landmarks.push_back(l);
    }
  }

  if (top.Has("walls")) {
    const json& arr = top.Arr("walls");
    for (size_t i = 0; i < arr.size(); ++i) {
      std::string p = Index(top.Path("walls"), i);
      r.Array(arr[i], p);
      if (arr[i].size() != 2) r.Fail(p, "expected a segment [[x1, y1], [x2, y2]]");
      Wall w{r.Point(arr[i][0], p + "[0]"), r.Point(arr[i][1], p + "[1]"), "w" + std::to_string(i)};
      if ((w.b - w.a).Norm() < kTolerance) r.Fail(p, "wall has zero length");
      CheckInside(r, m, w.a, p + "[0]");
      CheckInside(r, m, w.b, p + "[1]");
      m.walls.push_back(w);
    }
  }

  if (top.Has("edges")) {
    const json& arr = top.Arr("edges");
    std::set<std::pair<int, int>> seen;
    auto node_ref = [&](const Obj& o, const std::string& key) {
      std::string id = o.Str(key);
      auto it = node_index.find(id);
      if (it == node_index.end())
        r.Fail(o.Path(key), "unknown node " + Quote(id) + DidYouMean(id, node_ids));
      return it->second;
    };
    for (size_t i = 0; i < arr.size(); ++i) {
      Obj o(r, arr[i], Index(top.Path("edges"), i), {"from", "to", "width"});
      Edge e;
      e.from = node_ref(o, "from");
      e.to = node_ref(o, "to");
      if (e.from == e.to) r.Fail(o.Path("to"), "an edge must join two different nodes");
      if (!seen.insert({std::min(e.from, e.to), std::max(e.from, e.to)}).second)
        r.Fail(o.path(), "duplicate edge between " + Quote(m.nodes[e.from].id) + " and " +
                             Quote(m.nodes[e.to].id));
      Vec2 a{m.nodes[e.from].x, m.nodes[e.from].y}, b{m.nodes[e.to].x, m.nodes[e.to].y};
      if ((b - a).Norm() < kTolerance) r.Fail(o.path(), "the two nodes are at the same place");
      e.width = o.Positive("width");
      m.edges.push_back(e);
    }
  }
  m.BuildIndex();
  // An edge is a corridor the robot drives along: it must not pass through a wall.
  for (size_t i = 0; i < m.edges.size(); ++i) {
    const Edge& e = m.edges[i];
    Vec2 a{m.nodes[e.from].x, m.nodes[e.from].y}, b{m.nodes[e.to].x, m.nodes[e.to].y};
    if (!m.LineOfSight(a, b))
      r.Fail(Index(top.Path("edges"), i), "edge " + Quote(m.nodes[e.from].id) + " - " +
                                              Quote(m.nodes[e.to].id) + " crosses a wall");
  }
  return m;
}

bool IsClassLabel(std::string_view label) {
  return !label.empty() && label[0] >= 'a' && label[0] <= 'z' &&
         label.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string_view::npos;
}

Map LoadMap(const std::string& path) { return ParseMap(ReadFile(path), path); }

}  // namespace semloc::map

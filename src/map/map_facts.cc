#include "map/map_facts.h"

#include <initializer_list>
#include <string_view>
#include <variant>

namespace semloc::map {

namespace {

using kb::ColumnType;
constexpr ColumnType S = ColumnType::kSymbol, N = ColumnType::kNumber, F = ColumnType::kFloat;

// A cell value before encoding: symbol text, integer, or float.
using Cell = std::variant<std::string_view, int64_t, double>;

class FactWriter {
 public:
  explicit FactWriter(kb::Database& db) : db_(db) {}

  kb::Relation& Declare(const std::string& name, std::vector<ColumnType> types,
                        std::vector<std::string> attributes) {
    return db_.Declare(name, std::move(types), std::move(attributes));
  }

  void Insert(kb::Relation& rel, std::initializer_list<Cell> cells) {
    std::vector<kb::Word> row;
    row.reserve(cells.size());
    for (const Cell& c : cells) {
      if (auto* s = std::get_if<std::string_view>(&c)) {
        row.push_back(kb::FromSymbol(db_.symbols().Intern(*s)));
      } else if (auto* n = std::get_if<int64_t>(&c)) {
        row.push_back(kb::FromNumber(*n));
      } else {
        row.push_back(kb::FromFloat(std::get<double>(c)));
      }
    }
    rel.Insert(row);
  }

 private:
  kb::Database& db_;
};

}  // namespace

void AddMapFacts(const Map& m, kb::Database& db) {
  FactWriter w(db);
  auto& landmark = w.Declare("landmark", {S, S, F, F, F}, {"id", "cls", "x", "y", "z"});
  auto& facing = w.Declare("landmark_facing", {S, F}, {"id", "theta"});
  auto& size = w.Declare("landmark_size", {S, F, F}, {"id", "w", "h"});
  for (const Landmark& l : m.landmarks) {
    w.Insert(landmark, {l.id, l.cls, l.x, l.y, l.z});
    if (l.has_facing) w.Insert(facing, {l.id, l.facing});
    w.Insert(size, {l.id, l.width, l.height});
  }
  auto& wall = w.Declare("wall", {S, F, F, F, F}, {"id", "x1", "y1", "x2", "y2"});
  for (const Wall& x : m.walls) w.Insert(wall, {x.id, x.a.x, x.a.y, x.b.x, x.b.y});
  auto& node = w.Declare("node", {S, F, F}, {"id", "x", "y"});
  for (const Node& n : m.nodes) w.Insert(node, {n.id, n.x, n.y});
  auto& edge = w.Declare("edge", {S, S, F}, {"from", "to", "width"});
  for (const Edge& e : m.edges) w.Insert(edge, {m.nodes[e.from].id, m.nodes[e.to].id, e.width});

  const Camera& c = m.camera;
  auto& camera =
      w.Declare("camera", {F, F, F, F}, {"fov", "max_range", "min_range", "mount_height"});
  w.Insert(camera, {c.fov, c.max_range, c.min_range, c.mount_height});
  w.Insert(w.Declare("camera_vertical_fov", {F}, {"vfov"}), {c.vertical_fov});

  const SymbolDefinitions& s = m.symbols;
  auto& dist = w.Declare("distance_symbol", {S, N, F, F}, {"name", "index", "upper", "reference"});
  for (size_t i = 0; i < s.distance.size(); ++i)
    w.Insert(dist, {s.distance[i].name, static_cast<int64_t>(i), s.distance[i].upper,
                    s.distance[i].reference});
  auto& bearing = w.Declare("bearing_symbol", {S, N}, {"name", "index"});
  for (size_t i = 0; i < s.bearing.size(); ++i)
    w.Insert(bearing, {s.bearing[i], static_cast<int64_t>(i)});
  auto& relation = w.Declare("relation_symbol", {S, N}, {"name", "index"});
  for (size_t i = 0; i < s.relation.size(); ++i)
    w.Insert(relation, {s.relation[i], static_cast<int64_t>(i)});
  auto& band = w.Declare("relation_band", {N, F}, {"index", "upper"});
  for (size_t i = 0; i < s.relation_upper.size(); ++i)
    w.Insert(band, {static_cast<int64_t>(i), s.relation_upper[i]});
  w.Insert(w.Declare("symbol_noise", {F, F, F, F},
                     {"sigma_r0", "sigma_r_per_m", "sigma_omega", "sigma_zeta"}),
           {s.sigma_r0, s.sigma_r_per_m, s.sigma_omega, s.sigma_zeta});
  w.Insert(w.Declare("map_bounds", {F, F, F, F}, {"xmin", "ymin", "xmax", "ymax"}),
           {m.min.x, m.min.y, m.max.x, m.max.y});
  w.Insert(w.Declare("map_info", {S, F}, {"name", "step_length"}), {m.name, m.step_length});
}

}  // namespace semloc::map

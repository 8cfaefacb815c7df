#include "plan/observation_predictor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include "common/error.h"

namespace semloc::plan {
namespace {

// Orderings tried when canonicalising ties (7! = 5040); beyond that the
// sorted order is kept (the observation may then get two ids).
constexpr long kMaxTieOrderings = 5040;

int IndexOf(const std::vector<std::string>& names, const std::string& name,
            const std::string& what) {
  auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    ThrowInput("planner: the contextual map names " + what + " '" + name +
               "', which the map does not define");
  return static_cast<int>(it - names.begin());
}

struct RawSighting {
  PredictedSighting s;
  int landmark = 0;  // map index
};

// One node context (node, heading) as read from the store.
struct RawContext {
  std::vector<RawSighting> sightings;
  std::map<std::pair<int, int>, int> relations;  // (a, b) landmark indices -> symbol
};

// The canonical observation of a context (see the header on ties).
PredictedObservation Canonical(const RawContext& raw) {
  std::vector<RawSighting> items = raw.sightings;
  auto key = [](const RawSighting& r) {
    return std::make_tuple(r.s.cls, r.s.distance, r.s.bearing, r.landmark);
  };
  std::sort(items.begin(), items.end(),
            [&](const RawSighting& a, const RawSighting& b) { return key(a) < key(b); });
  const int n = static_cast<int>(items.size());
  auto same = [&](int i, int j) {
    return items[i].s.cls == items[j].s.cls && items[i].s.distance == items[j].s.distance &&
           items[i].s.bearing == items[j].s.bearing;
  };
  // Tie groups [begin, end) of equal sightings.
  std::vector<std::pair<int, int>> groups;
  long orderings = 1;
  for (int i = 0; i < n;) {
    int j = i + 1;
    while (j < n && same(i, j)) ++j;
    if (j - i > 1) groups.push_back({i, j});
    for (int k = 2; k <= j - i && orderings <= kMaxTieOrderings; ++k) orderings *= k;
    i = j;
  }
  auto relation_of = [&](const std::vector<int>& order, int i, int j) {
    auto it = raw.relations.find({items[order[i]].landmark, items[order[j]].landmark});
    return it == raw.relations.end() ? -1 : it->second;
  };
  auto relations_for = [&](const std::vector<int>& order) {
    std::vector<int> rel;
    rel.reserve(static_cast<size_t>(n * (n - 1) / 2));
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) rel.push_back(relation_of(order, i, j));
    return rel;
  };
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::vector<int> best_order = order;
  std::vector<int> best = relations_for(order);
  int automorphisms = 1;
  if (!groups.empty() && orderings <= kMaxTieOrderings) {
    automorphisms = 0;
    // Every combination of permutations of the tie groups.
    auto visit = [&](auto&& self, size_t g) -> void {
      if (g == groups.size()) {
        std::vector<int> rel = relations_for(order);
        if (automorphisms == 0 || rel < best) {
          best = std::move(rel);
          best_order = order;
          automorphisms = 1;
        } else if (rel == best) {
          ++automorphisms;
        }
        return;
      }
      auto [b, e] = groups[g];
      std::sort(order.begin() + b, order.begin() + e);
      do self(self, g + 1);
      while (std::next_permutation(order.begin() + b, order.begin() + e));
    };
    visit(visit, 0);
  }
  PredictedObservation out;
  for (int i : best_order) out.sightings.push_back(items[i].s);
  out.relations = std::move(best);
  out.automorphisms = automorphisms;
  return out;
}

std::vector<int> Encode(const PredictedObservation& o) {
  std::vector<int> k;
  k.push_back(static_cast<int>(o.sightings.size()));
  for (const PredictedSighting& s : o.sightings) {
    k.push_back(s.cls);
    k.push_back(s.distance);
    k.push_back(s.bearing);
  }
  k.insert(k.end(), o.relations.begin(), o.relations.end());
  return k;
}

}  // namespace

ObservationPredictor::ObservationPredictor(contextmap::ContextualMap& contextual_map)
    : map_(contextual_map.map()) {
  if (map_.nodes.empty()) ThrowInput("planner: the map has no topological nodes to predict from");
  if (map_.symbols.bearing.size() != 8)
    ThrowInput("planner: the map must define 8 bearing sectors");
  for (const char* rel : {"sees", "relation"})
    if (contextual_map.database().Find(rel) == nullptr)
      ThrowInput(std::string("planner: the contextual map has no '") + rel +
                 "' relation; build it with rules/context.dl");
  std::set<std::string> class_set;
  for (const map::Landmark& l : map_.landmarks) class_set.insert(l.cls);
  classes_.assign(class_set.begin(), class_set.end());

  auto node_index = [&](const std::string& id) {
    std::optional<int> n = map_.FindNode(id);
    if (!n) ThrowInput("planner: the contextual map names node '" + id + "', not in the map");
    return *n;
  };
  auto landmark_index = [&](const std::string& id) {
    std::optional<int> l = map_.FindLandmark(id);
    if (!l) ThrowInput("planner: the contextual map names landmark '" + id + "', not in the map");
    return *l;
  };
  std::vector<std::string> distance_names;
  for (const map::DistanceSymbol& d : map_.symbols.distance) distance_names.push_back(d.name);
  const int slots = static_cast<int>(map_.nodes.size()) * 8;
  std::vector<RawContext> contexts(slots);
  for (const auto& row : contextual_map.Rows("sees")) {
    if (row.size() != 5) ThrowInput("planner: sees/5 expected in the contextual map");
    const int node = node_index(row[0]);
    const int sector = IndexOf(map_.symbols.bearing, row[1], "heading");
    RawSighting r;
    r.landmark = landmark_index(row[2]);
    r.s.landmark = row[2];
    r.s.cls = IndexOf(classes_, map_.landmarks[r.landmark].cls, "class");
    r.s.distance = IndexOf(distance_names, row[3], "distance symbol");
    r.s.bearing = IndexOf(map_.symbols.bearing, row[4], "bearing symbol");
    contexts[node * 8 + sector].sightings.push_back(std::move(r));
  }
  for (const auto& row : contextual_map.Rows("relation")) {
    if (row.size() != 5) ThrowInput("planner: relation/5 expected in the contextual map");
    const int node = node_index(row[0]);
    const int sector = IndexOf(map_.symbols.bearing, row[1], "heading");
    contexts[node * 8 + sector].relations[{landmark_index(row[2]), landmark_index(row[3])}] =
        IndexOf(map_.symbols.relation, row[4], "relation symbol");
  }

  // Nodes that can be nearest to some point of a cell: within d0 + 2h of its
  // centre, d0 the centre's nearest-node distance and h the half diagonal.
  const Vec2 margin{2.0, 2.0};
  node_grid_ = CandidateGrid(
      map_.min - margin, map_.max + margin, 0.1, static_cast<double>(map_.nodes.size()),
      [this](Vec2 centre, double h, std::vector<int>& out) {
        double d0 = std::numeric_limits<double>::infinity();
        for (const map::Node& n : map_.nodes) d0 = std::min(d0, (Vec2{n.x, n.y} - centre).Norm());
        for (size_t i = 0; i < map_.nodes.size(); ++i)
          if ((Vec2{map_.nodes[i].x, map_.nodes[i].y} - centre).Norm() <= d0 + 2 * h + 1e-9)
            out.push_back(static_cast<int>(i));
      });

  std::map<std::vector<int>, int> ids;
  auto intern = [&](PredictedObservation o) {
    auto [it, inserted] = ids.emplace(Encode(o), static_cast<int>(observations_.size()));
    if (inserted) observations_.push_back(std::move(o));
    return it->second;
  };
  intern(PredictedObservation{});  // id 0: nothing seen
  by_node_sector_.resize(slots);
  views_.reserve(slots);
  for (int i = 0; i < slots; ++i) {
    views_.push_back(Canonical(contexts[i]));
    by_node_sector_[i] = intern(views_.back());
  }
}

int ObservationPredictor::NearestSector(double theta) {
  // NormalizeAngle is the identity on (-pi, pi]; skip its std::remainder.
  if (!(theta > -std::numbers::pi && theta <= std::numbers::pi)) theta = NormalizeAngle(theta);
  long k = std::lround(theta / (std::numbers::pi / 4));
  return static_cast<int>(((k % 8) + 8) % 8);
}

int ObservationPredictor::NearestNode(const Pose2& pose) const {
  const Vec2 p = pose.position();
  if (!node_grid_.Contains(p)) return map_.NearestNode(p);
  std::span<const int> candidates = node_grid_.At(p);
  if (candidates.size() == 1) return candidates[0];  // most cells: one Voronoi region
  // Map::NearestNode's order (std::hypot distance, ties to the lower index)
  // on squared distances; hypot itself only where the two could disagree
  // (squared distances within 1e-12 of each other).
  int best = -1;
  Vec2 best_off;
  double best_d2 = 0;
  for (int i : candidates) {
    const Vec2 off = Vec2{map_.nodes[i].x, map_.nodes[i].y} - p;
    const double d2 = off.Dot(off);
    bool better;
    if (best < 0 || d2 < best_d2 * (1 - 1e-12)) {
      better = true;
    } else if (d2 > best_d2 * (1 + 1e-12)) {
      better = false;
    } else {
      const double d = off.Norm(), best_d = best_off.Norm();
      better = d < best_d || (d == best_d && i < best);
    }
    if (better) best = i, best_off = off, best_d2 = d2;
  }
  return best;
}

int ObservationPredictor::Predict(const Pose2& pose) const {
  return by_node_sector_[NearestNode(pose) * 8 + NearestSector(pose.theta)];
}

namespace {
int Slot(const map::Map& map, int node, int heading_sector) {
  if (node < 0 || node >= static_cast<int>(map.nodes.size()) || heading_sector < 0 ||
      heading_sector > 7)
    ThrowInput("planner: no node context (" + std::to_string(node) + ", " +
               std::to_string(heading_sector) + ")");
  return node * 8 + heading_sector;
}
}  // namespace

int ObservationPredictor::PredictAt(int node, int heading_sector) const {
  return by_node_sector_[Slot(map_, node, heading_sector)];
}

const PredictedObservation& ObservationPredictor::ViewAt(int node, int heading_sector) const {
  return views_[Slot(map_, node, heading_sector)];
}

std::string ObservationPredictor::Describe(int id) const {
  const PredictedObservation& o = observations_.at(id);
  if (o.sightings.empty()) return "nothing";
  std::string out;
  for (const PredictedSighting& s : o.sightings) {
    if (!out.empty()) out += ", ";
    out += classes_[s.cls] + " " + map_.symbols.distance[s.distance].name + " " +
           map_.symbols.bearing[s.bearing];
  }
  const int n = static_cast<int>(o.sightings.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      int r = o.relations[PredictedObservation::PairIndex(i, j, n)];
      out += "; " + std::to_string(j) + " " + (r < 0 ? "?" : map_.symbols.relation[r]) + " of " +
             std::to_string(i);
    }
  return out;
}

}  // namespace semloc::plan

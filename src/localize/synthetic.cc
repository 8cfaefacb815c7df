#include "localize/synthetic.h"

#include <cmath>
#include <random>
#include <string>

namespace semloc::localize {

map::Map MakeArena(const ArenaSpec& spec) {
  map::Map m;
  m.name = "synthetic arena";
  m.source_path = "<synthetic>";
  m.symbols = map::DefaultSymbols();
  m.min = {0, 0};
  m.max = {spec.width, spec.height};
  int cols = std::max(1, static_cast<int>(std::floor(spec.width / spec.node_spacing)));
  int rows = std::max(1, static_cast<int>(std::floor(spec.height / spec.node_spacing)));
  double sx = spec.width / cols, sy = spec.height / rows;
  // Nodes at cell centres so that the corridors (width = spacing) tile the
  // arena.
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      m.nodes.push_back({"n" + std::to_string(r * cols + c), (c + 0.5) * sx, (r + 0.5) * sy});
  double width = std::max(sx, sy);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      int i = r * cols + c;
      if (c + 1 < cols) m.edges.push_back({i, i + 1, width});
      if (r + 1 < rows) m.edges.push_back({i, i + cols, width});
    }
  m.walls = {{{0, 0}, {spec.width, 0}, "w0"},
             {{spec.width, 0}, {spec.width, spec.height}, "w1"},
             {{spec.width, spec.height}, {0, spec.height}, "w2"},
             {{0, spec.height}, {0, 0}, "w3"}};
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> ux(0.3, spec.width - 0.3), uy(0.3, spec.height - 0.3);
  for (int i = 0; i < spec.landmarks; ++i) {
    map::Landmark l;
    l.id = "L" + std::to_string(i);
    l.cls = "c" + std::to_string(i % std::max(1, spec.classes));
    l.x = ux(rng);
    l.y = uy(rng);
    l.z = m.camera.mount_height;
    l.width = 0.1;
    l.height = 0.3;
    l.has_facing = false;
    m.landmarks.push_back(l);
  }
  m.BuildIndex();
  return m;
}

std::vector<log::Frame> SimulateLog(const map::Map& map, const std::vector<Pose2>& path,
                                    const SimulatedSensor& sensor) {
  std::mt19937_64 rng(sensor.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<log::Frame> frames;
  int next_id = 0;
  for (size_t i = 0; i < path.size(); ++i) {
    log::Frame f;
    f.t = i * sensor.dt;
    const Pose2& p = path[i];
    if (i > 0) {
      const Pose2& q = path[i - 1];
      double c = std::cos(q.theta), s = std::sin(q.theta);
      double dx = p.x - q.x, dy = p.y - q.y;
      f.odom.kind = log::Odometry::Kind::kIncrement;
      f.odom.dx = c * dx + s * dy;
      f.odom.dy = -s * dx + c * dy;
      f.odom.dtheta = AngleDiff(p.theta, q.theta);
    }
    for (int l : map.VisibleLandmarks(p)) {
      const map::Landmark& lm = map.landmarks[l];
      log::Detection d;
      d.id = "d" + std::to_string(next_id++);
      d.label = lm.cls;
      d.score = sensor.score;
      Vec2 lp{lm.x, lm.y};
      d.range = std::max(0.0, (lp - p.position()).Norm() + sensor.range_sigma * unit(rng));
      d.bearing = NormalizeAngle(BearingTo(p, lp) + sensor.bearing_sigma * unit(rng));
      f.detections.push_back(d);
    }
    f.truth = p;
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<Pose2> RectangleLoop(const ArenaSpec& spec, double margin, double speed, double dt,
                                 int laps) {
  std::vector<Vec2> corners = {{margin, margin},
                               {spec.width - margin, margin},
                               {spec.width - margin, spec.height - margin},
                               {margin, spec.height - margin}};
  std::vector<Pose2> path;
  double step = speed * dt;
  for (int lap = 0; lap < laps; ++lap)
    for (int k = 0; k < 4; ++k) {
      Vec2 a = corners[k], b = corners[(k + 1) % 4];
      Vec2 d = b - a;
      double len = d.Norm(), heading = std::atan2(d.y, d.x);
      for (double s = 0; s < len; s += step) {
        Vec2 p = a + d * (s / len);
        path.push_back({p.x, p.y, heading});
      }
    }
  return path;
}

}  // namespace semloc::localize

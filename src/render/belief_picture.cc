#include "render/belief_picture.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "imageio/image_io.h"

namespace semloc::render {

namespace {

// World (metres, y up) to image (pixels, y down) with a margin, a title band
// above the map and a legend band right of it (so that the legend never hides
// particles, the truth or the estimate).
class Projection {
 public:
  Projection(Vec2 min, Vec2 max, int max_side_px) : min_(min) {
    double w = std::max(max.x - min.x, 1e-3), h = std::max(max.y - min.y, 1e-3);
    scale_ = (max_side_px - 2 * kMargin) / std::max(w, h);
    map_right_ = static_cast<int>(std::ceil(w * scale_)) + 2 * kMargin;
    width_ = map_right_ + kLegendBandPx;
    height_ = static_cast<int>(std::ceil(h * scale_)) + 2 * kMargin + kTitleBand;
    max_y_ = max.y;
  }
  int map_right() const { return map_right_; }
  int map_top() const { return kTitleBand + kMargin; }
  cv::Point operator()(Vec2 p) const {
    return {static_cast<int>(std::lround(kMargin + (p.x - min_.x) * scale_)),
            static_cast<int>(std::lround(kTitleBand + kMargin + (max_y_ - p.y) * scale_))};
  }
  double scale() const { return scale_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  static constexpr int kMargin = 20;
  static constexpr int kTitleBand = 24;
  Vec2 min_;
  double max_y_ = 0, scale_ = 1;
  int map_right_ = 0, width_ = 0, height_ = 0;
};

// A stable, distinct colour per landmark class (BGR), in order of first use.
cv::Scalar ClassColour(size_t index) {
  static constexpr int kPalette[][3] = {{0, 170, 255}, {255, 120, 0},  {0, 0, 220},
                                        {0, 160, 0},   {200, 0, 200},  {160, 160, 0},
                                        {0, 110, 160}, {120, 60, 200}, {90, 90, 90}};
  const auto& c = kPalette[index % (sizeof kPalette / sizeof kPalette[0])];
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

void DrawPoseArrow(cv::Mat& image, const Projection& proj, const Pose2& pose, double length_m,
                   const cv::Scalar& colour, int thickness) {
  Vec2 tip = pose.position() + Vec2{std::cos(pose.theta), std::sin(pose.theta)} * length_m;
  cv::arrowedLine(image, proj(pose.position()), proj(tip), colour, thickness, cv::LINE_AA, 0, 0.35);
}

}  // namespace

void WriteBeliefPng(const BeliefScene& scene, const std::string& path,
                    const PictureOptions& options) {
  if (scene.map == nullptr) ThrowRuntime("belief picture: no map given");
  const map::Map& m = *scene.map;
  Projection proj(m.min, m.max, std::max(200, options.max_side_px));
  cv::Mat image(proj.height(), proj.width(), CV_8UC3, cv::Scalar(255, 255, 255));

  for (const map::Edge& e : m.edges) {
    const map::Node& a = m.nodes[e.from];
    const map::Node& b = m.nodes[e.to];
    cv::line(image, proj({a.x, a.y}), proj({b.x, b.y}), cv::Scalar(225, 225, 225),
             std::max(1, static_cast<int>(e.width * proj.scale() * 0.9)), cv::LINE_AA);
  }
  for (const map::Wall& w : m.walls)
    cv::line(image, proj(w.a), proj(w.b), cv::Scalar(40, 40, 40), 2, cv::LINE_AA);
  if (options.draw_nodes) {
    for (const map::Node& n : m.nodes)
      cv::circle(image, proj({n.x, n.y}), 4, cv::Scalar(80, 200, 80), 1, cv::LINE_AA);
  }

  // Particles, shaded by the weight of the small image cell they fall in
  // (relative to the heaviest cell): a mode of many resampled, equally
  // weighted particles is dark, the thin floor of scattered ones pale, as in
  // the paper's figs 5 and 6. Shading single particles by their own weight
  // would draw a resampled belief in one tone.
  constexpr int kCellPx = 6;
  std::map<std::pair<int, int>, double> cell_weight;
  auto cell_of = [&](const WeightedPose& p) {
    cv::Point c = proj(p.pose.position());
    return std::pair<int, int>{c.x / kCellPx, c.y / kCellPx};
  };
  for (const auto& p : scene.particles) cell_weight[cell_of(p)] += p.weight;
  double max_cell = 0;
  for (const auto& [cell, w] : cell_weight) max_cell = std::max(max_cell, w);
  std::vector<std::pair<double, const WeightedPose*>> order;
  for (const auto& p : scene.particles)
    order.emplace_back(max_cell > 0 ? cell_weight[cell_of(p)] / max_cell : 1.0, &p);
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [share, p] : order) {
    int shade = static_cast<int>(230 - 200 * std::sqrt(share));
    cv::circle(image, proj(p->pose.position()), share > 0.5 ? 2 : 1, cv::Scalar(255, shade, shade),
               cv::FILLED, cv::LINE_AA);
  }

  std::map<std::string, size_t> class_index;
  for (const map::Landmark& l : m.landmarks) {
    auto [it, inserted] = class_index.emplace(l.cls, class_index.size());
    cv::Point c = proj({l.x, l.y});
    cv::Scalar colour = ClassColour(it->second);
    cv::rectangle(image, c - cv::Point(5, 5), c + cv::Point(5, 5), colour, cv::FILLED);
    if (options.draw_landmark_ids)
      cv::putText(image, l.id, c + cv::Point(7, -6), cv::FONT_HERSHEY_SIMPLEX, 0.35,
                  cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }

  if (scene.truth) DrawPoseArrow(image, proj, *scene.truth, 0.8, cv::Scalar(0, 160, 0), 2);
  if (scene.estimate) DrawPoseArrow(image, proj, *scene.estimate, 0.8, cv::Scalar(0, 0, 230), 2);

  // Legend, in its band: classes in order of first use, then truth / estimate.
  const int x = proj.map_right();
  int y = proj.map_top() + 8;
  std::vector<std::pair<size_t, std::string>> legend;
  for (const auto& [name, index] : class_index) legend.emplace_back(index, name);
  std::sort(legend.begin(), legend.end());
  for (const auto& [index, name] : legend) {
    cv::rectangle(image, {x, y - 8}, {x + 8, y}, ClassColour(index), cv::FILLED);
    cv::putText(image, name, {x + 14, y}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(30, 30, 30), 1,
                cv::LINE_AA);
    y += 14;
  }
  cv::putText(image, "truth", {x + 14, y}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(0, 160, 0), 1,
              cv::LINE_AA);
  cv::putText(image, "estimate", {x + 14, y + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
              cv::Scalar(0, 0, 230), 1, cv::LINE_AA);
  if (!scene.title.empty())
    cv::putText(image, scene.title, {10, 17}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);

  imageio::WriteImage(path, image);
}

}  // namespace semloc::render

#include "map/spatial_grid.h"

#include <algorithm>
#include <cmath>

namespace semloc::map {

SpatialGrid::SpatialGrid(Vec2 min, Vec2 max, double cell) : min_(min), cell_(cell) {
  double w = std::max(max.x - min.x, 1e-9), h = std::max(max.y - min.y, 1e-9);
  unbounded_ = !std::isfinite(w) || !std::isfinite(h);
  if (unbounded_) w = h = cell_ = 1;  // one cell holds everything
  if (!(cell_ > 0) || !std::isfinite(cell_)) cell_ = std::max(w, h);
  while ((std::ceil(w / cell_) * std::ceil(h / cell_)) > static_cast<double>(kMaxCells)) cell_ *= 2;
  cols_ = std::max(1, static_cast<int>(std::ceil(w / cell_)));
  rows_ = std::max(1, static_cast<int>(std::ceil(h / cell_)));
  cells_.resize(static_cast<size_t>(cols_) * rows_);
  max_ = {min_.x + cols_ * cell_, min_.y + rows_ * cell_};
}

// The cell coordinate of t along an axis of n cells; NaN and values beyond
// either end go to the border cells.
static int Clamp(double t, int n) {
  if (!(t > 0)) return 0;
  if (t >= n - 1) return n - 1;
  return static_cast<int>(t);
}

int SpatialGrid::Col(double x) const { return Clamp(std::floor((x - min_.x) / cell_), cols_); }

int SpatialGrid::Row(double y) const { return Clamp(std::floor((y - min_.y) / cell_), rows_); }

bool SpatialGrid::Clip(Vec2& a, Vec2& b) const {
  if (unbounded_) return true;
  // Liang-Barsky against the grid's rectangle.
  double t0 = 0, t1 = 1;
  Vec2 d = b - a;
  const double p[] = {-d.x, d.x, -d.y, d.y};
  const double q[] = {a.x - min_.x, max_.x - a.x, a.y - min_.y, max_.y - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    double t = q[i] / p[i];
    if (p[i] < 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
  }
  if (!(t0 <= t1)) return false;  // also false for NaN
  Vec2 from = a + d * t0, to = a + d * t1;
  a = from, b = to;
  return true;
}

size_t SpatialGrid::CellIndex(Vec2 p) const {
  return static_cast<size_t>(Row(p.y)) * cols_ + Col(p.x);
}

bool SpatialGrid::Contains(Vec2 p) const {
  return !unbounded_ && p.x >= min_.x && p.x <= max_.x && p.y >= min_.y && p.y <= max_.y;
}

void SpatialGrid::CellBounds(size_t index, Vec2& lo, Vec2& hi) const {
  const double col = static_cast<double>(index % cols_), row = static_cast<double>(index / cols_);
  lo = {min_.x + col * cell_, min_.y + row * cell_};
  hi = {lo.x + cell_, lo.y + cell_};
}

std::vector<Vec2> SpatialGrid::SamplesAlong(Vec2 a, Vec2 b) const {
  // Every point of the segment is within a quarter cell of a sample.
  if (cols_ == 1 && rows_ == 1) return {a};
  double len = (b - a).Norm();
  int n = static_cast<int>(std::ceil(len / (0.5 * cell_)));
  n = std::max(n, 1);
  std::vector<Vec2> out;
  out.reserve(n + 1);
  for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return out;
}

void SpatialGrid::AddPoint(int id, Vec2 p) { cells_[CellIndex(p)].push_back(id); }

void SpatialGrid::AddSegment(int id, Vec2 a, Vec2 b, double inflation) {
  // A point within `inflation` of the segment is within inflation + cell/4
  // of a sample; the block of k cells around the sample's cell covers at
  // least k cells of distance from it in every direction.
  // An inflation wider than the grid reaches every cell (a corridor 1e23 m
  // wide must not overflow the int, nor NaN reach the cast).
  const double reach = std::ceil((inflation + 0.25 * cell_) / cell_);
  const int span = std::max(cols_, rows_);
  const int k = reach < span ? std::max(static_cast<int>(reach), 1) : span;
  // The union of the samples' blocks, row by row. Consecutive samples are at
  // most half a cell apart along a straight segment, so their cells differ
  // by at most one in each direction: the samples whose blocks reach a row
  // are consecutive and their column ranges overlap, and the union in each
  // row is one range of columns. Kept as that range per row, the cost is
  // samples x rows of a block plus the cells covered, not samples x cells of
  // a block (a corridor as wide as the map touched every cell per sample).
  const std::vector<Vec2> samples = SamplesAlong(a, b);
  int first_row = rows_, last_row = -1;
  for (Vec2 s : samples) {
    first_row = std::min(first_row, std::max(Row(s.y) - k, 0));
    last_row = std::max(last_row, std::min(Row(s.y) + k, rows_ - 1));
  }
  if (last_row < first_row) return;
  std::vector<int> from(last_row - first_row + 1, cols_), to(last_row - first_row + 1, -1);
  for (Vec2 s : samples) {
    const int sc = Col(s.x), sr = Row(s.y);
    const int c0 = std::max(sc - k, 0), c1 = std::min(sc + k, cols_ - 1);
    for (int r = std::max(sr - k, 0); r <= std::min(sr + k, rows_ - 1); ++r) {
      from[r - first_row] = std::min(from[r - first_row], c0);
      to[r - first_row] = std::max(to[r - first_row], c1);
    }
  }
  for (int r = first_row; r <= last_row; ++r) {
    for (int c = from[r - first_row]; c <= to[r - first_row]; ++c)
      cells_[static_cast<size_t>(r) * cols_ + c].push_back(id);
  }
}

}  // namespace semloc::map

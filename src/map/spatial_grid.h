// SpatialGrid: a uniform grid over a rectangle whose cells list the ids of
// the points and segments registered in them. Internal to the map stage.
//
// Contract: a segment registered with inflation r is listed in every cell
// that any point within r of it falls in (and possibly a few more), so a
// query need only look at the cells its own geometry falls in. Points outside
// the rectangle are clamped to the border cells on insert and on query, which
// keeps the contract for them too.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "common/geometry.h"

namespace semloc::map {

class SpatialGrid {
 public:
  // A grid covering [min, max] with square cells of about `cell` metres; the
  // cell grows when needed to keep at most kMaxCells cells.
  SpatialGrid(Vec2 min, Vec2 max, double cell);

  double cell_size() const { return cell_; }
  int cols() const { return cols_; }
  int rows() const { return rows_; }

  void AddPoint(int id, Vec2 p);
  void AddSegment(int id, Vec2 a, Vec2 b, double inflation);

  // Ids listed in the cell containing p.
  std::span<const int> At(Vec2 p) const { return Cell(CellIndex(p)); }
  std::span<const int> Cell(size_t index) const { return cells_[index]; }
  size_t CellIndex(Vec2 p) const;
  // True when p lies in the grid's rectangle, which the cells tile exactly
  // (false for NaN, and always for a grid too large for doubles): only then
  // is CellIndex(p) the cell that holds p rather than a clamped border cell.
  bool Contains(Vec2 p) const;
  // The rectangle [lo, hi] of cell `index`.
  void CellBounds(size_t index, Vec2& lo, Vec2& hi) const;

  // Calls fn(cell index) for each distinct cell the segment a-b passes
  // through (sampled every half cell, so consecutive repeats are skipped).
  // The parts of a-b outside the grid's rectangle are skipped: whatever the
  // grid holds was registered inside it.
  template <typename Fn>
  void ForEachCellOnSegment(Vec2 a, Vec2 b, Fn&& fn) const;
  // Calls fn(cell index) for every cell overlapping the box [lo, hi].
  template <typename Fn>
  void ForEachCellInBox(Vec2 lo, Vec2 hi, Fn&& fn) const;
  // Calls fn(cell index) for the cells at Chebyshev distance `ring` from the
  // cell of p; returns false when the ring lies wholly outside the grid.
  template <typename Fn>
  bool ForEachCellOnRing(Vec2 p, int ring, Fn&& fn) const;

  static constexpr size_t kMaxCells = size_t{1} << 22;

 private:
  int Col(double x) const;
  int Row(double y) const;
  std::vector<Vec2> SamplesAlong(Vec2 a, Vec2 b) const;
  // Clips a-b to the grid's rectangle; false when it lies wholly outside.
  bool Clip(Vec2& a, Vec2& b) const;

  Vec2 min_, max_;
  bool unbounded_ = false;  // extent too large for doubles: a single cell
  double cell_;
  int cols_, rows_;
  std::vector<std::vector<int>> cells_;
};

template <typename Fn>
void SpatialGrid::ForEachCellOnSegment(Vec2 a, Vec2 b, Fn&& fn) const {
  if (!Clip(a, b)) return;
  size_t last = static_cast<size_t>(-1);
  for (Vec2 s : SamplesAlong(a, b)) {
    size_t c = CellIndex(s);
    if (c != last) fn(c);
    last = c;
  }
}

template <typename Fn>
void SpatialGrid::ForEachCellInBox(Vec2 lo, Vec2 hi, Fn&& fn) const {
  int c0 = Col(lo.x), c1 = Col(hi.x), r0 = Row(lo.y), r1 = Row(hi.y);
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) fn(static_cast<size_t>(r) * cols_ + c);
}

template <typename Fn>
bool SpatialGrid::ForEachCellOnRing(Vec2 p, int ring, Fn&& fn) const {
  int pc = Col(p.x), pr = Row(p.y);
  int c0 = pc - ring, c1 = pc + ring, r0 = pr - ring, r1 = pr + ring;
  if (c0 < 0 && r0 < 0 && c1 >= cols_ && r1 >= rows_) return false;
  for (int r = std::max(r0, 0); r <= std::min(r1, rows_ - 1); ++r) {
    for (int c = std::max(c0, 0); c <= std::min(c1, cols_ - 1); ++c) {
      if (r != r0 && r != r1 && c != c0 && c != c1) continue;  // interior
      fn(static_cast<size_t>(r) * cols_ + c);
    }
  }
  return true;
}

}  // namespace semloc::map

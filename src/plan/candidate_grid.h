// CandidateGrid: a raster over a box whose cells each list the items (node or
// edge indices) that can matter to a point of the cell, filled once by a
// caller-supplied function. The planner's ObservationPredictor uses it to
// answer "nearest node" for tens of thousands of particle poses per plan
// with a cell lookup and a few exact tests, where the map's own query walks
// rings of grid cells. The answers are those of the exact tests on the
// candidates; the grid only prunes. Immutable after construction.
#pragma once

#include <algorithm>
#include <functional>
#include <span>
#include <vector>

#include "common/geometry.h"

namespace semloc::plan {

class CandidateGrid {
 public:
  // fill(centre, half_diagonal, out) appends the candidates of the cell with
  // that centre. The cell size grows beyond `cell` so that cells x
  // cost_per_cell stays under a budget (large maps).
  using Fill = std::function<void(Vec2 centre, double half_diagonal, std::vector<int>& out)>;
  CandidateGrid(Vec2 min, Vec2 max, double cell, double cost_per_cell, const Fill& fill);
  CandidateGrid() = default;

  bool Contains(Vec2 p) const {
    return p.x >= min_.x && p.y >= min_.y && p.x < max_.x && p.y < max_.y;
  }
  // Candidates of p's cell; p must be Contains()ed.
  std::span<const int> At(Vec2 p) const {
    const int cx = std::min(cols_ - 1, static_cast<int>((p.x - min_.x) / cell_));
    const int cy = std::min(rows_ - 1, static_cast<int>((p.y - min_.y) / cell_));
    const size_t c = static_cast<size_t>(cy) * cols_ + cx;
    return {items_.data() + offsets_[c], offsets_[c + 1] - offsets_[c]};
  }
  double cell_size() const { return cell_; }

 private:
  Vec2 min_, max_;
  double cell_ = 1;
  int cols_ = 0, rows_ = 0;
  std::vector<size_t> offsets_;  // cell -> start in items_ (cells + 1 entries)
  std::vector<int> items_;
};

}  // namespace semloc::plan

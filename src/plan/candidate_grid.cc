#include "plan/candidate_grid.h"

#include <algorithm>
#include <cmath>

namespace semloc::plan {

CandidateGrid::CandidateGrid(Vec2 min, Vec2 max, double cell, double cost_per_cell,
                             const Fill& fill)
    : min_(min) {
  constexpr double kBudget = 2e7;  // fill work, in cost_per_cell units
  const double width = std::max(max.x - min.x, 1e-6), height = std::max(max.y - min.y, 1e-6);
  cell_ = std::max(cell, std::sqrt(width * height * std::max(cost_per_cell, 1.0) / kBudget));
  cols_ = std::max(1, static_cast<int>(std::ceil(width / cell_)));
  rows_ = std::max(1, static_cast<int>(std::ceil(height / cell_)));
  max_ = {min_.x + cols_ * cell_, min_.y + rows_ * cell_};
  offsets_.reserve(static_cast<size_t>(cols_) * rows_ + 1);
  offsets_.push_back(0);
  const double half_diagonal = cell_ * std::sqrt(2.0) / 2;
  for (int y = 0; y < rows_; ++y)
    for (int x = 0; x < cols_; ++x) {
      fill({min_.x + (x + 0.5) * cell_, min_.y + (y + 0.5) * cell_}, half_diagonal, items_);
      offsets_.push_back(items_.size());
    }
}

}  // namespace semloc::plan

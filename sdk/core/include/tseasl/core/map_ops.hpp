#pragma once
// Derived maps: conservative resampling and the distance field to lethal cells.

#include "tseasl/core/costmap.hpp"

#include <vector>

namespace tseasl {

/// Resamples a map to `resolution`, keeping the origin. Each target cell takes the worst value of
/// the source cells it overlaps: lethal if any is lethal, else inscribed if any is, else the
/// highest known cost; unknown only when every overlapped source cell is unknown. An obstacle is
/// never lost, at any ratio (up or down).
[[nodiscard]] CostMap resampleConservative(const CostMap& map, double resolution);

/// Euclidean distance (m) from each cell centre to the centre of the nearest blocking cell
/// (lethal, or unknown when the policy says unknown is lethal). Cells outside the map do not
/// block. A map without blocking cells gets +infinity everywhere.
class DistanceField {
 public:
  DistanceField() = default;
  DistanceField(const CostMap& map, const UnknownCellPolicy& policy);

  [[nodiscard]] float at(int i, int j) const {
    return data_[static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) +
                 static_cast<std::size_t>(i)];
  }
  [[nodiscard]] const std::vector<float>& data() const { return data_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<float> data_;
};

}  // namespace tseasl

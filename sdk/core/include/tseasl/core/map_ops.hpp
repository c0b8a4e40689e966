#pragma once
// Derived maps: conservative resampling and the distance field to lethal cells.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/zero_paged.hpp"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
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
///
/// Two ways to build it:
///  - exact everywhere, computed at once (DistanceField(map, policy));
///  - exact up to `max_distance` and +infinity beyond, computed tile by tile when first read
///    (DistanceField(shared map, policy, max_distance)): a check that only asks "nearer than d?"
///    for d <= max_distance gets the same answers, and a plan on a 2000 x 2000 map pays for the
///    tiles near its query. Each tile is a distance transform of the tile grown by max_distance,
///    which holds every blocking cell that close to it, so its values are the exact ones.
/// Reading is thread-safe (a tile is computed once, under a lock).
class DistanceField {
 public:
  static constexpr int kTile = 64;  ///< cells per tile side (lazy fields)

  DistanceField() = default;
  DistanceField(const CostMap& map, const UnknownCellPolicy& policy);
  DistanceField(std::shared_ptr<const CostMap> map, const UnknownCellPolicy& policy, double max_distance);
  DistanceField(DistanceField&&) noexcept = default;
  DistanceField& operator=(DistanceField&&) noexcept = default;

  [[nodiscard]] float at(int i, int j) const {
    ensureTile(i / kTile, j / kTile);
    return data_[static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) +
                 static_cast<std::size_t>(i)];
  }
  /// Makes the cells in [i0, i1] x [j0, j1] (clamped to the map) readable through data().
  void ensure(int i0, int j0, int i1, int j1) const {
    if (lazy_ == nullptr) return;
    const int ti0 = std::max(0, i0) / kTile;
    const int tj0 = std::max(0, j0) / kTile;
    const int ti1 = std::min(width_ - 1, i1) / kTile;
    const int tj1 = std::min(height_ - 1, j1) / kTile;
    for (int tj = tj0; tj <= tj1; ++tj)
      for (int ti = ti0; ti <= ti1; ++ti) ensureTile(ti, tj);
  }
  /// Row-major distances; in a lazy field only the cells made readable (at, ensure) are valid.
  [[nodiscard]] const float* data() const { return data_.data(); }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  /// +infinity for an exact field.
  [[nodiscard]] double maxDistance() const { return max_distance_; }
  /// Tiles computed so far (lazy fields; all of them for an exact one).
  [[nodiscard]] std::size_t tilesComputed() const;
  [[nodiscard]] std::size_t tileCount() const {
    return static_cast<std::size_t>(tiles_w_) * static_cast<std::size_t>(tiles_h_);
  }
  /// Bytes of distances in memory.
  [[nodiscard]] std::size_t residentBytes() const { return data_.residentBytes(); }

 private:
  struct Lazy {
    std::shared_ptr<const CostMap> map;
    UnknownCellPolicy policy;
    std::vector<std::atomic<std::uint8_t>> ready;
    std::mutex mutex;
  };
  void ensureTile(int ti, int tj) const {
    if (lazy_ == nullptr) return;
    if (lazy_->ready[tileIndex(ti, tj)].load(std::memory_order_acquire) == 0) computeTile(ti, tj);
  }
  void computeTile(int ti, int tj) const;
  [[nodiscard]] std::size_t tileIndex(int ti, int tj) const {
    return static_cast<std::size_t>(tj) * static_cast<std::size_t>(tiles_w_) + static_cast<std::size_t>(ti);
  }

  int width_ = 0;
  int height_ = 0;
  int tiles_w_ = 0;
  int tiles_h_ = 0;
  double max_distance_ = std::numeric_limits<double>::infinity();
  mutable ZeroPagedArray<float> data_;
  std::unique_ptr<Lazy> lazy_;  ///< null for an exact field
};

}  // namespace tseasl

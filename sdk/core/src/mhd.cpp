#include "tseasl/core/mhd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace tseasl {

namespace {

/// Exact point-to-polyline distances through a uniform grid over the polyline's segments: each
/// segment is listed in every cell its bounding box touches; a query visits rings of cells around
/// its own and stops once the best distance is no larger than the nearest unvisited ring can be.
class PolylineIndex {
 public:
  PolylineIndex(const Trajectory& t, double cell) : t_(t), cell_(cell) {
    lo_ = hi_ = t.front().position();
    for (const auto& p : t.points) {
      lo_ = lo_.cwiseMin(p.position());
      hi_ = hi_.cwiseMax(p.position());
    }
    w_ = static_cast<int>(std::floor((hi_.x() - lo_.x()) / cell_)) + 1;
    h_ = static_cast<int>(std::floor((hi_.y() - lo_.y()) / cell_)) + 1;
    cells_.resize(static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_));
    for (std::size_t k = 0; k + 1 < t.size(); ++k) {
      const Vec2 a = t.points[k].position();
      const Vec2 b = t.points[k + 1].position();
      const auto [i0, j0] = cellOf(a.cwiseMin(b));
      const auto [i1, j1] = cellOf(a.cwiseMax(b));
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) cells_[index(i, j)].push_back(static_cast<std::uint32_t>(k));
      }
    }
  }

  [[nodiscard]] double distance(const Vec2& p) const {
    const auto [ci, cj] = cellOf(p);  // may lie outside the grid
    const int max_ring =
        std::max({std::abs(ci), std::abs(ci - (w_ - 1)), std::abs(cj), std::abs(cj - (h_ - 1))});
    double best = std::numeric_limits<double>::infinity();
    for (int ring = 0; ring <= max_ring; ++ring) {
      for (int j = cj - ring; j <= cj + ring; ++j) {
        const bool edge_row = j == cj - ring || j == cj + ring;
        for (int i = ci - ring; i <= ci + ring; i += edge_row ? 1 : 2 * std::max(ring, 1)) {
          if (i < 0 || j < 0 || i >= w_ || j >= h_) continue;
          for (const std::uint32_t k : cells_[index(i, j)]) {
            best = std::min(best, segmentDistance(t_.points[k].position(), t_.points[k + 1].position(), p));
          }
        }
      }
      if (best <= ring * cell_) break;  // every unvisited segment is at least ring * cell away
    }
    return best;
  }

 private:
  static double segmentDistance(const Vec2& a, const Vec2& b, const Vec2& p) {
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (a + t * ab - p).norm();
  }
  [[nodiscard]] std::pair<int, int> cellOf(const Vec2& p) const {
    return {static_cast<int>(std::floor((p.x() - lo_.x()) / cell_)),
            static_cast<int>(std::floor((p.y() - lo_.y()) / cell_))};
  }
  [[nodiscard]] std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(i);
  }
  const Trajectory& t_;
  double cell_;
  Vec2 lo_, hi_;
  int w_ = 0, h_ = 0;
  std::vector<std::vector<std::uint32_t>> cells_;
};

}  // namespace

double directedMhd(const Trajectory& a, const Trajectory& b, double sample_step) {
  if (a.empty()) return 0.0;
  if (b.empty()) return std::numeric_limits<double>::infinity();
  // By distance travelled: a turn in place adds no samples (the robot stays where it is).
  const Trajectory samples = a.size() > 1 ? a.resampled(sample_step, false) : a;
  double sum = 0.0;
  if (b.size() == 1) {
    for (const auto& p : samples.points) {
      const double d = (p.position() - b.front().position()).norm();
      sum += d < kMhdZeroTolerance ? 0.0 : d;
    }
    return sum / static_cast<double>(samples.size());
  }
  const PolylineIndex index(b, 1.0);
  for (const auto& p : samples.points) {
    const double d = index.distance(p.position());
    sum += d < kMhdZeroTolerance ? 0.0 : d;
  }
  return sum / static_cast<double>(samples.size());
}

double symmetricMhd(const Trajectory& a, const Trajectory& b, double sample_step) {
  return std::max(directedMhd(a, b, sample_step), directedMhd(b, a, sample_step));
}

}  // namespace tseasl

#include "tseasl/core/map_ops.hpp"

#include "tseasl/core/error.hpp"
#include "tseasl/core/terrain.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tseasl {

namespace {
// Severity order used to merge cells: unknown < free < cost < inscribed < lethal.
int severity(std::uint8_t v) {
  return v == cost::kUnknown ? -1 : v;
}
}  // namespace

CostMap resampleConservative(const CostMap& map, double resolution) {
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    throw Error("resample: resolution must be positive, got " + std::to_string(resolution));
  }
  const double src_r = map.resolution();
  GridInfo info = map.info();
  info.resolution = resolution;
  // Cover the whole source extent (a partial last cell is kept rather than dropped).
  info.width = std::max(1, static_cast<int>(std::ceil(map.width() * src_r / resolution - 1e-9)));
  info.height = std::max(1, static_cast<int>(std::ceil(map.height() * src_r / resolution - 1e-9)));
  CostMap out(info, cost::kUnknown);
  constexpr double kEps = 1e-9;
  for (int j = 0; j < info.height; ++j) {
    const int sj0 = std::max(0, static_cast<int>(std::floor(j * resolution / src_r + kEps)));
    const int sj1 =
        std::min(map.height() - 1, static_cast<int>(std::ceil((j + 1) * resolution / src_r - kEps)) - 1);
    for (int i = 0; i < info.width; ++i) {
      const int si0 = std::max(0, static_cast<int>(std::floor(i * resolution / src_r + kEps)));
      const int si1 =
          std::min(map.width() - 1, static_cast<int>(std::ceil((i + 1) * resolution / src_r - kEps)) - 1);
      int worst = -1;
      for (int sj = sj0; sj <= std::max(sj0, sj1); ++sj) {
        for (int si = si0; si <= std::max(si0, si1); ++si) {
          worst = std::max(worst, severity(map.at(si, sj)));
        }
      }
      out.set(i, j, worst < 0 ? cost::kUnknown : static_cast<std::uint8_t>(worst));
    }
  }
  // The ground is a surface, not an obstacle: sampled bilinearly at the new cell centres.
  if (map.hasElevation()) setElevationFrom(out, ElevationGrid{map.info(), map.elevation()});
  return out;
}

namespace {
/// Distances (m) over the window [i0, i1) x [j0, j1) of `map` into out (row length out_stride,
/// out pointing at the window's cell (oi, oj)'s slot), for the cells [oi, oi + ow) x [oj, oj + oh)
/// inside it; those beyond `max_distance` get +infinity. Returns false (nothing written) when the
/// window has no blocking cell.
bool windowDistances(const CostMap& map, const UnknownCellPolicy& policy, int i0, int j0, int i1, int j1,
                     int oi, int oj, int ow, int oh, double max_distance, float* out,
                     std::size_t out_stride) {
  // distanceTransform measures the distance to the nearest zero pixel: blocking cells are zero.
  cv::Mat src(j1 - j0, i1 - i0, CV_8U);
  bool any_blocking = false;
  for (int j = j0; j < j1; ++j) {
    auto* row = src.ptr<std::uint8_t>(j - j0);
    const std::uint8_t* cells = map.cells().data() + map.index(0, j);
    for (int i = i0; i < i1; ++i) {
      const bool blocking = policy.effective(cells[i]) == cost::kLethal;
      any_blocking = any_blocking || blocking;
      row[i - i0] = blocking ? 0 : 255;
    }
  }
  if (!any_blocking) return false;
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const auto r = static_cast<float>(map.resolution());
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int j = 0; j < oh; ++j) {
    const auto* row = dist.ptr<float>(oj - j0 + j) + (oi - i0);
    float* o = out + static_cast<std::size_t>(j) * out_stride;
    for (int i = 0; i < ow; ++i) {
      const float d = row[i] * r;
      o[i] = static_cast<double>(d) > max_distance ? kInf : d;
    }
  }
  return true;
}

void fillInfinity(float* out, std::size_t stride, int w, int h) {
  for (int j = 0; j < h; ++j)
    std::fill_n(out + static_cast<std::size_t>(j) * stride, w, std::numeric_limits<float>::infinity());
}
}  // namespace

DistanceField::DistanceField(const CostMap& map, const UnknownCellPolicy& policy)
    : width_(map.width()),
      height_(map.height()),
      tiles_w_((map.width() + kTile - 1) / kTile),
      tiles_h_((map.height() + kTile - 1) / kTile) {
  data_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
  if (width_ == 0 || height_ == 0) return;
  const auto w = static_cast<std::size_t>(width_);
  if (!windowDistances(map, policy, 0, 0, width_, height_, 0, 0, width_, height_, max_distance_, data_.data(),
                       w))
    fillInfinity(data_.data(), w, width_, height_);
}

DistanceField::DistanceField(std::shared_ptr<const CostMap> map, const UnknownCellPolicy& policy,
                             double max_distance)
    : width_(map->width()),
      height_(map->height()),
      tiles_w_((map->width() + kTile - 1) / kTile),
      tiles_h_((map->height() + kTile - 1) / kTile),
      max_distance_(max_distance),
      lazy_(std::make_unique<Lazy>()) {
  data_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
  lazy_->map = std::move(map);
  lazy_->policy = policy;
  lazy_->ready = std::vector<std::atomic<std::uint8_t>>(tileCount());
}

void DistanceField::computeTile(int ti, int tj) const {
  std::lock_guard lock(lazy_->mutex);
  auto& ready = lazy_->ready[tileIndex(ti, tj)];
  if (ready.load(std::memory_order_relaxed) != 0) return;
  const CostMap& map = *lazy_->map;
  // Every blocking cell within max_distance of the tile lies within `margin` cells of it.
  const double reach = std::ceil(max_distance_ / map.resolution()) + 1.0;
  const int margin = static_cast<int>(std::min(reach, static_cast<double>(std::max(width_, height_))));
  const int oi = ti * kTile;
  const int oj = tj * kTile;
  const int ow = std::min(kTile, width_ - oi);
  const int oh = std::min(kTile, height_ - oj);
  const auto w = static_cast<std::size_t>(width_);
  float* out = data_.data() + static_cast<std::size_t>(oj) * w + static_cast<std::size_t>(oi);
  if (!windowDistances(map, lazy_->policy, std::max(0, oi - margin), std::max(0, oj - margin),
                       std::min(width_, oi + ow + margin), std::min(height_, oj + oh + margin), oi, oj, ow,
                       oh, max_distance_, out, w))
    fillInfinity(out, w, ow, oh);
  ready.store(1, std::memory_order_release);
}

std::size_t DistanceField::tilesComputed() const {
  if (lazy_ == nullptr) return tileCount();
  std::size_t n = 0;
  for (const auto& r : lazy_->ready) n += r.load(std::memory_order_relaxed);
  return n;
}

}  // namespace tseasl

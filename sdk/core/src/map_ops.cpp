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

DistanceField::DistanceField(const CostMap& map, const UnknownCellPolicy& policy)
    : width_(map.width()), height_(map.height()) {
  // distanceTransform measures the distance to the nearest zero pixel: blocking cells are zero.
  cv::Mat src(height_, width_, CV_8U);
  bool any_blocking = false;
  for (int j = 0; j < height_; ++j) {
    auto* row = src.ptr<std::uint8_t>(j);
    for (int i = 0; i < width_; ++i) {
      const bool blocking = policy.effective(map.at(i, j)) == cost::kLethal;
      any_blocking = any_blocking || blocking;
      row[i] = blocking ? 0 : 255;
    }
  }
  data_.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_),
               std::numeric_limits<float>::infinity());
  if (!any_blocking) return;
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const auto r = static_cast<float>(map.resolution());
  for (int j = 0; j < height_; ++j) {
    const auto* row = dist.ptr<float>(j);
    for (int i = 0; i < width_; ++i) {
      data_[static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(i)] =
          row[i] * r;
    }
  }
}

}  // namespace tseasl

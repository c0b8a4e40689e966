#include "tseasl/core/homotopy.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

namespace tseasl {

namespace {

// Sub-cell precision for OpenCV's drawing: coordinates in 1/16 of a cell.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;

std::vector<cv::Point> toPixels(const CostMap& map, const Trajectory& t) {
  const GridInfo& g = map.info();
  std::vector<cv::Point> out;
  out.reserve(t.size());
  for (const auto& p : t.points) {
    // The centre of cell (i, j) is pixel (i, j).
    out.emplace_back(static_cast<int>(std::lround(((p.x - g.origin_x) / g.resolution - 0.5) * kScale)),
                     static_cast<int>(std::lround(((p.y - g.origin_y) / g.resolution - 0.5) * kScale)));
  }
  return out;
}

}  // namespace

bool passObstaclesOnDifferentSides(const CostMap& map, const Trajectory& a, const Trajectory& b,
                                   double clearance) {
  if (a.size() < 2 || b.size() < 2 || map.width() == 0 || map.height() == 0) return false;
  const Trajectory rest = b.trimmedAt(b.project(a.front().pose()));
  const std::vector<cv::Point> pa = toPixels(map, a);
  const std::vector<cv::Point> pb = toPixels(map, rest);
  // The ring a, then b backwards: where the two cross, it encloses one lobe per side change.
  std::vector<cv::Point> ring = pa;
  ring.insert(ring.end(), pb.rbegin(), pb.rend());
  cv::Mat between(map.height(), map.width(), CV_8U, cv::Scalar(0));
  cv::fillPoly(between, std::vector<std::vector<cv::Point>>{ring}, cv::Scalar(255), cv::LINE_8, kShift);
  // Take away the band within `clearance` of either route.
  const int thickness = 2 * static_cast<int>(std::ceil(clearance / map.resolution())) + 1;
  cv::polylines(between, std::vector<std::vector<cv::Point>>{pa, pb}, false, cv::Scalar(0), thickness,
                cv::LINE_8, kShift);
  for (int j = 0; j < map.height(); ++j) {
    const auto* row = between.ptr<std::uint8_t>(j);
    for (int i = 0; i < map.width(); ++i) {
      if (row[i] != 0 && map.at(i, j) == cost::kLethal) return true;
    }
  }
  return false;
}

}  // namespace tseasl

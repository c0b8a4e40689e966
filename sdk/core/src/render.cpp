#include "tseasl/core/render.hpp"

#include "tseasl/core/error.hpp"
#include "tseasl/core/map_ops.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace tseasl {

struct MapCanvas::Impl {
  cv::Mat image;  // BGR
  GridInfo info;
  int scale = 1;

  [[nodiscard]] cv::Point toPixel(const Vec2& p) const {
    const double fx = (p.x() - info.origin_x) / info.resolution * scale;
    const double fy = (p.y() - info.origin_y) / info.resolution * scale;
    return {static_cast<int>(std::lround(fx)), static_cast<int>(std::lround(info.height * scale - fy))};
  }
  static cv::Scalar bgr(Rgb c) {
    return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)};
  }
};

MapCanvas::MapCanvas(const CostMap& map, double inflation_radius, int pixels_per_cell)
    : impl_(std::make_unique<Impl>()) {
  impl_->info = map.info();
  impl_->scale = std::max(1, pixels_per_cell);
  const DistanceField df(map, UnknownCellPolicy{});
  cv::Mat cells(map.height(), map.width(), CV_8UC3);
  for (int j = 0; j < map.height(); ++j) {
    auto* row = cells.ptr<cv::Vec3b>(map.height() - 1 - j);
    for (int i = 0; i < map.width(); ++i) {
      const std::uint8_t v = map.at(i, j);
      cv::Vec3b px;
      if (v == cost::kLethal) {
        px = {0, 0, 0};
      } else if (v == cost::kUnknown) {
        px = {215, 200, 190};
      } else if (v == cost::kInscribed || static_cast<double>(df.at(i, j)) < inflation_radius) {
        px = {150, 150, 150};
      } else {
        // Costs shade white -> tan.
        const double t = v / 252.0;
        px = {static_cast<std::uint8_t>(255 - 120 * t), static_cast<std::uint8_t>(255 - 70 * t),
              static_cast<std::uint8_t>(255 - 30 * t)};
      }
      row[i] = px;
    }
  }
  if (impl_->scale > 1) {
    cv::resize(cells, impl_->image, cv::Size(), impl_->scale, impl_->scale, cv::INTER_NEAREST);
  } else {
    impl_->image = cells;
  }
}

MapCanvas::~MapCanvas() = default;

void MapCanvas::drawPoints(const std::vector<Vec2>& points, Rgb color, int radius_px) {
  for (const auto& p : points)
    cv::circle(impl_->image, impl_->toPixel(p), radius_px, Impl::bgr(color), cv::FILLED);
}

void MapCanvas::drawTrajectory(const Trajectory& traj, Rgb color, int thickness_px) {
  const cv::Scalar bgr = Impl::bgr(color);
  if (traj.forwardOnly()) {
    std::vector<cv::Point> pts;
    pts.reserve(traj.size());
    for (const auto& p : traj.points) pts.push_back(impl_->toPixel(p.position()));
    if (pts.size() >= 2) cv::polylines(impl_->image, pts, false, bgr, thickness_px, cv::LINE_AA);
    return;
  }
  // Forward solid, reverse dashed (0.3 m on, 0.3 m off), a ring where the robot turns in place.
  constexpr double kDash = 0.3;
  for (const auto& seg : traj.segments()) {
    if (seg.direction == Direction::kTurnInPlace) {
      const int r = std::max(3, static_cast<int>(std::lround(0.35 / impl_->info.resolution * impl_->scale)));
      cv::circle(impl_->image, impl_->toPixel(traj.points[seg.first].position()), r, bgr, 1, cv::LINE_AA);
      continue;
    }
    for (std::size_t k = seg.first; k < seg.last; ++k) {
      const auto& a = traj.points[k];
      const auto& b = traj.points[k + 1];
      const bool on = seg.direction == Direction::kForward ||
                      static_cast<long>(std::floor(0.5 * (a.s + b.s) / kDash)) % 2 == 0;
      if (on) {
        cv::line(impl_->image, impl_->toPixel(a.position()), impl_->toPixel(b.position()), bgr, thickness_px,
                 cv::LINE_AA);
      }
    }
  }
}

void MapCanvas::drawPolygon(const std::vector<Vec2>& polygon, Rgb color, int thickness_px) {
  std::vector<cv::Point> pts;
  for (const auto& p : polygon) pts.push_back(impl_->toPixel(p));
  if (pts.size() >= 2) cv::polylines(impl_->image, pts, true, Impl::bgr(color), thickness_px, cv::LINE_AA);
}

void MapCanvas::drawCircle(const Vec2& centre, double radius_m, Rgb color, int thickness_px) {
  const int r = static_cast<int>(std::lround(radius_m / impl_->info.resolution * impl_->scale));
  cv::circle(impl_->image, impl_->toPixel(centre), r, Impl::bgr(color), thickness_px, cv::LINE_AA);
}

void MapCanvas::drawText(const std::string& text, int x_px, int y_px, Rgb color, double scale) {
  cv::putText(impl_->image, text, {x_px, y_px}, cv::FONT_HERSHEY_SIMPLEX, scale, Impl::bgr(color), 1,
              cv::LINE_AA);
}

int MapCanvas::widthPx() const {
  return impl_->image.cols;
}
int MapCanvas::heightPx() const {
  return impl_->image.rows;
}

void MapCanvas::save(const std::filesystem::path& png) const {
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path());
  if (!cv::imwrite(png.string(), impl_->image)) throw Error(png.string() + ": cannot be written");
}

}  // namespace tseasl

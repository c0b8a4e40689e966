#include "tseasl/core/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tseasl {

namespace {
double segmentDistance(const Vec2& a, const Vec2& b, const Vec2& p, double* fraction) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  if (fraction != nullptr) *fraction = t;
  return (a + t * ab - p).norm();
}

TrajectoryPoint lerp(const TrajectoryPoint& a, const TrajectoryPoint& b, double f) {
  TrajectoryPoint p;
  p.x = a.x + f * (b.x - a.x);
  p.y = a.y + f * (b.y - a.y);
  p.yaw = normalizeAngle(a.yaw + f * normalizeAngle(b.yaw - a.yaw));
  p.kappa = a.kappa + f * (b.kappa - a.kappa);
  p.s = a.s + f * (b.s - a.s);
  p.v = a.v + f * (b.v - a.v);
  p.t = a.t + f * (b.t - a.t);
  return p;
}
}  // namespace

Trajectory Trajectory::fromPoses(const std::vector<Pose2>& poses) {
  Trajectory t;
  t.points.reserve(poses.size());
  for (const auto& p : poses) {
    TrajectoryPoint q;
    q.x = p.x;
    q.y = p.y;
    q.yaw = p.yaw;
    t.points.push_back(q);
  }
  t.recomputeArcLength();
  t.recomputeCurvature();
  return t;
}

void Trajectory::recomputeArcLength() {
  double s = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (k > 0) s += (points[k].position() - points[k - 1].position()).norm();
    points[k].s = s;
  }
}

void Trajectory::recomputeCurvature() {
  const std::size_t n = points.size();
  if (n < 2) {
    for (auto& p : points) p.kappa = 0.0;
    return;
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1;
    const std::size_t b = k + 1 == n ? n - 1 : k + 1;
    const double ds = points[b].s - points[a].s;
    points[k].kappa = ds > 1e-9 ? normalizeAngle(points[b].yaw - points[a].yaw) / ds : 0.0;
  }
}

TrajectoryPoint Trajectory::interpolateAtArcLength(double s) const {
  if (points.empty()) return {};
  if (s <= points.front().s) return points.front();
  if (s >= points.back().s) return points.back();
  const auto it = std::upper_bound(points.begin(), points.end(), s,
                                   [](double v, const TrajectoryPoint& p) { return v < p.s; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double span = b.s - a.s;
  return lerp(a, b, span > 0.0 ? (s - a.s) / span : 0.0);
}

Trajectory Trajectory::resampled(double ds) const {
  Trajectory out;
  if (points.size() < 2 || !(ds > 0.0)) {
    out.points = points;
    return out;
  }
  const double total = length();
  const auto n = static_cast<std::size_t>(std::floor(total / ds));
  out.points.reserve(n + 2);
  for (std::size_t k = 0; k <= n; ++k)
    out.points.push_back(interpolateAtArcLength(static_cast<double>(k) * ds));
  if (total - static_cast<double>(n) * ds > 1e-9) out.points.push_back(points.back());
  return out;
}

Trajectory::Projection Trajectory::project(const Vec2& p, std::size_t from_segment) const {
  Projection best;
  best.distance = std::numeric_limits<double>::infinity();
  if (points.empty()) return best;
  if (points.size() == 1) {
    best.distance = (points.front().position() - p).norm();
    return best;
  }
  for (std::size_t k = std::min(from_segment, points.size() - 2); k + 1 < points.size(); ++k) {
    double f = 0.0;
    const double d = segmentDistance(points[k].position(), points[k + 1].position(), p, &f);
    if (d < best.distance) {
      best.distance = d;
      best.segment = k;
      best.fraction = f;
      best.s = points[k].s + f * (points[k + 1].s - points[k].s);
    }
  }
  return best;
}

Trajectory Trajectory::trimmedFrom(double s) const {
  Trajectory out;
  if (points.empty()) return out;
  const TrajectoryPoint first = interpolateAtArcLength(s);
  out.points.push_back(first);
  for (const auto& p : points) {
    if (p.s > first.s + 1e-9) out.points.push_back(p);
  }
  const double s0 = out.points.front().s;
  const double t0 = out.points.front().t;
  for (auto& p : out.points) {
    p.s -= s0;
    p.t -= t0;
  }
  return out;
}

double distanceToPolyline(const Trajectory& traj, const Vec2& p) {
  if (traj.points.empty()) return std::numeric_limits<double>::infinity();
  if (traj.points.size() == 1) return (traj.points.front().position() - p).norm();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < traj.points.size(); ++k) {
    best =
        std::min(best, segmentDistance(traj.points[k].position(), traj.points[k + 1].position(), p, nullptr));
  }
  return best;
}

}  // namespace tseasl

#include "tseasl/core/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tseasl {

const char* toString(Direction direction) {
  switch (direction) {
    case Direction::kForward: return "forward";
    case Direction::kReverse: return "reverse";
    case Direction::kTurnInPlace: return "turn_in_place";
  }
  return "?";
}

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
  p.omega = a.omega + f * (b.omega - a.omega);
  p.direction = b.direction;
  return p;
}

/// The sense of rotation of a step of a turn in place: +1, -1, or 0 for a step that turns nothing.
int turnSense(const TrajectoryPoint& a, const TrajectoryPoint& b) {
  const double d = normalizeAngle(b.yaw - a.yaw);
  return d > 1e-12 ? 1 : d < -1e-12 ? -1 : 0;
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

std::vector<Trajectory::Segment> Trajectory::segments() const {
  std::vector<Segment> out;
  if (points.size() < 2) {
    out.push_back({0, points.empty() ? 0 : points.size() - 1,
                   points.empty() ? Direction::kForward : points.front().direction});
    return out;
  }
  Segment current{0, 1, points[1].direction};
  int sense = current.direction == Direction::kTurnInPlace ? turnSense(points[0], points[1]) : 0;
  for (std::size_t k = 1; k + 1 < points.size(); ++k) {
    const Direction d = points[k + 1].direction;
    bool split = d != current.direction;
    if (!split && d == Direction::kTurnInPlace) {
      const int step_sense = turnSense(points[k], points[k + 1]);
      split = step_sense != 0 && sense != 0 && step_sense != sense;
      if (step_sense != 0) sense = step_sense;
    }
    if (split) {
      out.push_back(current);
      current = {k, k + 1, d};
      sense = d == Direction::kTurnInPlace ? turnSense(points[k], points[k + 1]) : 0;
    } else {
      current.last = k + 1;
    }
  }
  out.push_back(current);
  return out;
}

Trajectory::Segment Trajectory::segmentOf(std::size_t k) const {
  for (const Segment& seg : segments()) {
    if (k < seg.last || seg.last + 1 >= points.size()) return seg;
  }
  return {};
}

bool Trajectory::forwardOnly() const {
  return std::all_of(points.begin() + (points.empty() ? 0 : 1), points.end(),
                     [](const TrajectoryPoint& p) { return p.direction == Direction::kForward; });
}

double Trajectory::reverseLength() const {
  double metres = 0.0;
  for (std::size_t k = 1; k < points.size(); ++k) {
    if (points[k].direction == Direction::kReverse) metres += points[k].s - points[k - 1].s;
  }
  return metres;
}

int Trajectory::turnsInPlace() const {
  if (points.size() < 2) return 0;
  const auto segs = segments();
  return static_cast<int>(std::count_if(
      segs.begin(), segs.end(), [](const Segment& s) { return s.direction == Direction::kTurnInPlace; }));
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
  std::vector<double> kappa(n, 0.0);
  for (const Segment& seg : segments()) {
    if (seg.direction == Direction::kTurnInPlace) continue;
    for (std::size_t k = seg.first; k <= seg.last; ++k) {
      const std::size_t a = k == seg.first ? seg.first : k - 1;
      const std::size_t b = k == seg.last ? seg.last : k + 1;
      const double ds = points[b].s - points[a].s;
      // A cusp point belongs to both of its segments: the one it starts keeps its value.
      kappa[k] = ds > 1e-9 ? normalizeAngle(points[b].yaw - points[a].yaw) / ds : 0.0;
    }
  }
  for (std::size_t k = 0; k < n; ++k) points[k].kappa = kappa[k];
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

TrajectoryPoint Trajectory::interpolate(std::size_t k, double fraction) const {
  if (points.empty()) return {};
  if (k + 1 >= points.size()) return points.back();
  return lerp(points[k], points[k + 1], fraction);
}

Trajectory Trajectory::resampled(double ds, bool keep_turns) const {
  Trajectory out;
  if (points.size() < 2 || !(ds > 0.0)) {
    out.points = points;
    return out;
  }
  if (forwardOnly()) {
    const double total = length();
    const auto n = static_cast<std::size_t>(std::floor(total / ds));
    out.points.reserve(n + 2);
    for (std::size_t k = 0; k <= n; ++k)
      out.points.push_back(interpolateAtArcLength(static_cast<double>(k) * ds));
    if (total - static_cast<double>(n) * ds > 1e-9) out.points.push_back(points.back());
    return out;
  }
  out.points.push_back(points.front());
  for (const Segment& seg : segments()) {
    if (seg.direction == Direction::kTurnInPlace) {
      if (keep_turns) {
        out.points.insert(out.points.end(), points.begin() + static_cast<std::ptrdiff_t>(seg.first) + 1,
                          points.begin() + static_cast<std::ptrdiff_t>(seg.last) + 1);
      } else {
        out.points.push_back(points[seg.last]);
      }
      continue;
    }
    // Samples every ds from the segment's start, by its own steps.
    const double s0 = points[seg.first].s;
    const double s1 = points[seg.last].s;
    std::size_t k = seg.first;
    for (double s = s0 + ds; s < s1 - 1e-9; s += ds) {
      while (k + 1 < seg.last && points[k + 1].s < s) ++k;
      const double span = points[k + 1].s - points[k].s;
      out.points.push_back(lerp(points[k], points[k + 1], span > 0.0 ? (s - points[k].s) / span : 0.0));
    }
    out.points.push_back(points[seg.last]);
  }
  return out;
}

Trajectory::Projection Trajectory::project(const Pose2& pose, std::size_t from_segment) const {
  Projection best;
  best.distance = std::numeric_limits<double>::infinity();
  if (points.empty()) return best;
  const Vec2 p = pose.position();
  if (points.size() == 1) {
    best.distance = (points.front().position() - p).norm();
    return best;
  }
  const auto nearestOver = [&](std::size_t from, std::size_t to) {  // steps from..to-1
    Projection out;
    out.distance = std::numeric_limits<double>::infinity();
    for (std::size_t k = from; k < to; ++k) {
      double f = 0.0;
      const double d = segmentDistance(points[k].position(), points[k + 1].position(), p, &f);
      if (d < out.distance) {
        out.distance = d;
        out.segment = k;
        out.fraction = f;
        out.s = points[k].s + f * (points[k + 1].s - points[k].s);
      }
    }
    return out;
  };
  std::size_t from = std::min(from_segment, points.size() - 2);
  if (forwardOnly()) return nearestOver(from, points.size() - 1);
  for (;;) {
    const Segment seg = segmentOf(from);
    from = std::max(from, seg.first);
    bool finished = false;
    if (seg.direction == Direction::kTurnInPlace) {
      // The first step whose end the robot's heading has not passed, and how far into it.
      best = {seg.last - 1, 1.0, (points[seg.last].position() - p).norm(), points[seg.last].s};
      double left = 0.0;
      bool found = false;
      for (std::size_t k = from; k < seg.last; ++k) {
        const double delta = normalizeAngle(points[k + 1].yaw - points[k].yaw);
        if (found) {
          left += std::abs(delta);
          continue;
        }
        if (std::abs(delta) < 1e-12) continue;
        const double u = normalizeAngle(pose.yaw - points[k].yaw) / delta;
        if (u >= 1.0) continue;
        const double f = std::clamp(u, 0.0, 1.0);
        best = {k, f, (points[k].position() - p).norm(), points[k].s};
        left += (1.0 - f) * std::abs(delta);
        found = true;
      }
      finished = left <= kTurnReach;
    } else {
      best = nearestOver(from, seg.last);
      finished = points[seg.last].s - best.s <= kCuspReach;
    }
    if (!finished || seg.last + 1 >= points.size()) return best;
    from = seg.last;  // the robot is done with this segment: on to the next
  }
}

Trajectory Trajectory::trimmedAt(const Projection& at) const {
  if (points.empty() || forwardOnly()) return trimmedFrom(at.s);
  Trajectory out;
  const std::size_t k = std::min(at.segment, points.size() - 1);
  TrajectoryPoint first = interpolate(k, at.fraction);
  if (k + 1 < points.size()) first.direction = points[k + 1].direction;
  out.points.push_back(first);
  const std::size_t next = at.fraction >= 1.0 - 1e-12 ? k + 2 : k + 1;
  for (std::size_t i = next; i < points.size(); ++i) out.points.push_back(points[i]);
  const double s0 = first.s;
  const double t0 = first.t;
  for (auto& q : out.points) {
    q.s = std::max(0.0, q.s - s0);
    q.t -= t0;
  }
  return out;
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

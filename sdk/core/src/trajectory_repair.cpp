#include "tseasl/core/trajectory_repair.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace tseasl {

std::string RepairOptions::validate() const {
  std::ostringstream out;
  if (!(station_spacing > 0.0)) {
    out << "station_spacing must be positive, got " << station_spacing;
  } else if (!(lateral_range >= 0.0)) {
    out << "lateral_range must not be negative, got " << lateral_range;
  } else if (!(lateral_step > 0.0) || lateral_range / lateral_step > 200.0) {
    out << "lateral_step must be positive and give at most 401 offsets, got " << lateral_step;
  } else if (!(max_lateral_rate > 0.0)) {
    out << "max_lateral_rate must be positive, got " << max_lateral_rate;
  } else if (!(deviation_weight >= 0.0)) {
    out << "deviation_weight must not be negative, got " << deviation_weight;
  } else if (!(rejoin_distance >= 0.0)) {
    out << "rejoin_distance must not be negative, got " << rejoin_distance;
  } else if (!(approach_distance >= 0.0)) {
    out << "approach_distance must not be negative, got " << approach_distance;
  } else if (!(detour_rejoin_distance >= 0.0)) {
    out << "detour_rejoin_distance must not be negative, got " << detour_rejoin_distance;
  }
  return out.str();
}

namespace {

/// How the reference being repaired is driven: forwards from the robot (a trajectory that never
/// changes direction), or one segment of one that does: perhaps backwards (its points then in the
/// frame of travel, the body turned by pi against it) and perhaps not starting where the robot is
/// (no leave to start inside the footprint padding).
struct Stretch {
  bool reverse = false;
  bool from_robot = true;
  [[nodiscard]] Pose2 body(const TrajectoryPoint& p) const {
    return {p.x, p.y, reverse ? normalizeAngle(p.yaw + std::numbers::pi) : p.yaw};
  }
  [[nodiscard]] double cap(const RobotModel& robot, double kappa) const {
    return reverse ? robot.reverseSpeedCap(kappa) : robot.curvatureSpeedCap(kappa);
  }
  [[nodiscard]] double factor(const RobotModel& robot) const {
    return reverse ? robot.reverse.cost_factor : 1.0;
  }
};

/// Blocked-pose checks along a stretch, in order: from the robot the leading poses may be inside
/// the footprint padding (MarginExit); elsewhere the padded footprint counts from the first pose.
class StretchChecker {
 public:
  StretchChecker(const CollisionChecker& checker, const Stretch& stretch)
      : checker_(checker), stretch_(stretch) {
    if (stretch.from_robot) margin_.emplace(checker);
  }
  [[nodiscard]] bool blocked(const TrajectoryPoint& p) {
    const Pose2 pose = stretch_.body(p);
    return margin_ ? margin_->blocked(pose) : checker_.inCollision(pose);
  }

 private:
  const CollisionChecker& checker_;
  Stretch stretch_;
  std::optional<MarginExit> margin_;
};

/// Samples of `path` every `step` metres, the largest step up to h that divides its length.
struct Samples {
  std::vector<TrajectoryPoint> points;
  double step = 0.0;
};
Samples sampleEvery(const Trajectory& path, double h) {
  Samples out;
  const double length = path.length();
  const auto n = static_cast<std::size_t>(std::ceil(length / h));
  out.step = length / static_cast<double>(std::max<std::size_t>(1, n));
  out.points.reserve(n + 1);
  for (std::size_t i = 0; i <= n; ++i)
    out.points.push_back(path.interpolateAtArcLength(static_cast<double>(i) * out.step));
  return out;
}

/// Indices of the first and last blocked samples, checked from the robot (MarginExit); first is
/// samples.size() when none is.
std::pair<std::size_t, std::size_t> collidingSpan(const std::vector<TrajectoryPoint>& samples,
                                                  const CollisionChecker& checker, const Stretch& stretch) {
  std::size_t first = samples.size();
  std::size_t last = 0;
  StretchChecker margin(checker, stretch);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (margin.blocked(samples[i])) {
      first = std::min(first, i);
      last = i;
    }
  }
  return {first, last};
}

/// The reference sampled every h metres, and the stations as sample indices.
struct Reference {
  std::vector<TrajectoryPoint> samples;
  std::vector<std::size_t> stations;
  std::vector<double>
      station_max_kappa;  ///< largest |kappa| of the reference from each station on to the next two
  double h = 0.1;
};

/// Samples the reference every ~h metres; stations every `station_spacing` over the window from
/// `approach` metres before its first colliding sample to `rejoin` metres past its last one (the
/// whole reference when none collides).
Reference sampleReference(const Trajectory& reference, const CollisionChecker& checker,
                          const Stretch& stretch, double station_spacing, double approach, double rejoin,
                          double h) {
  Reference ref;
  Samples sampled = sampleEvery(reference, h);
  ref.samples = std::move(sampled.points);
  const std::size_t n = ref.samples.size() - 1;
  const double step = sampled.step;
  ref.h = step;
  const auto [first_collision, last_collision] = collidingSpan(ref.samples, checker, stretch);
  const bool collides = first_collision <= n;
  const auto samplesOver = [step](double metres) {
    return static_cast<std::size_t>(std::ceil(metres / step));
  };
  const std::size_t window_begin =
      collides && first_collision > samplesOver(approach) ? first_collision - samplesOver(approach) : 0;
  const std::size_t window_end = collides ? std::min(n, last_collision + samplesOver(rejoin)) : n;
  const auto per_station =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(station_spacing / step)));
  for (std::size_t i = window_begin; i < window_end; i += per_station) ref.stations.push_back(i);
  if (ref.stations.empty() || ref.stations.back() != window_end) ref.stations.push_back(window_end);
  for (std::size_t k = 0; k < ref.stations.size(); ++k) {
    const std::size_t end = ref.stations[std::min(k + 2, ref.stations.size() - 1)];
    double m = 0.0;
    for (std::size_t i = ref.stations[k]; i <= end; ++i) m = std::max(m, std::abs(ref.samples[i].kappa));
    ref.station_max_kappa.push_back(m);
  }
  return ref;
}

/// A quintic curve from pose a to pose b whose heading and curvature match both ends: the
/// Hermite form with end tangents of length `scale` and second derivatives kappa * scale^2 along
/// the normals, in power form.
class QuinticConnector {
 public:
  QuinticConnector(const TrajectoryPoint& a, const TrajectoryPoint& b, double scale) {
    const Vec2 p0{a.x, a.y};
    const Vec2 p1{b.x, b.y};
    const Vec2 t0{std::cos(a.yaw), std::sin(a.yaw)};
    const Vec2 t1{std::cos(b.yaw), std::sin(b.yaw)};
    const Vec2 v0 = scale * t0;
    const Vec2 v1 = scale * t1;
    const Vec2 a0 = a.kappa * scale * scale * Vec2{-t0.y(), t0.x()};
    const Vec2 a1 = b.kappa * scale * scale * Vec2{-t1.y(), t1.x()};
    const Vec2 d = p1 - p0;
    c_ = {p0,
          v0,
          0.5 * a0,
          10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1,
          -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1,
          6.0 * d - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1};
  }
  [[nodiscard]] Vec2 at(double u) const {
    return c_[0] + u * (c_[1] + u * (c_[2] + u * (c_[3] + u * (c_[4] + u * c_[5]))));
  }
  [[nodiscard]] Vec2 velocity(double u) const {
    return c_[1] + u * (2.0 * c_[2] + u * (3.0 * c_[3] + u * (4.0 * c_[4] + u * 5.0 * c_[5])));
  }
  [[nodiscard]] double curvature(double u) const {
    const Vec2 v = velocity(u);
    const Vec2 acc = 2.0 * c_[2] + u * (6.0 * c_[3] + u * (12.0 * c_[4] + u * 20.0 * c_[5]));
    const double speed = v.norm();
    if (speed < 1e-9) return std::numeric_limits<double>::infinity();
    return (v.x() * acc.y() - v.y() * acc.x()) / (speed * speed * speed);
  }

 private:
  std::array<Vec2, 6> c_;
};

class RepairGraph {
 public:
  RepairGraph(const Reference& ref, const CollisionChecker& checker, const RepairOptions& o,
              const Stretch& stretch)
      : ref_(ref),
        checker_(checker),
        o_(o),
        stretch_(stretch),
        offsets_(static_cast<int>(std::lround(o.lateral_range / o.lateral_step))) {}

  [[nodiscard]] int lateralCount() const { return 2 * offsets_ + 1; }
  [[nodiscard]] double offset(int j) const { return (j - offsets_) * o_.lateral_step; }
  [[nodiscard]] std::uint32_t id(std::size_t station, int j) const {
    return static_cast<std::uint32_t>(station * static_cast<std::size_t>(lateralCount()) +
                                      static_cast<std::size_t>(j));
  }
  [[nodiscard]] std::size_t station(std::uint32_t s) const {
    return s / static_cast<std::uint32_t>(lateralCount());
  }
  [[nodiscard]] int lateral(std::uint32_t s) const {
    return static_cast<int>(s % static_cast<std::uint32_t>(lateralCount()));
  }
  [[nodiscard]] std::uint32_t start() const { return id(0, offsets_); }

  [[nodiscard]] std::size_t numStates() const {
    return ref_.stations.size() * static_cast<std::size_t>(lateralCount());
  }
  [[nodiscard]] double heuristic(std::uint32_t s) const {
    const double remaining = static_cast<double>(ref_.stations.back() - ref_.stations[station(s)]) * ref_.h;
    return remaining / checker_.robot().max_speed;
  }
  [[nodiscard]] bool isGoal(std::uint32_t s) const {
    return station(s) + 1 == ref_.stations.size() && lateral(s) == offsets_;
  }
  template <class F>
  void forEachSuccessor(std::uint32_t s, F&& f) const {
    const std::size_t k = station(s);
    const int j = lateral(s);
    for (std::size_t m = 1; m <= 2 && k + m < ref_.stations.size(); ++m) {
      const double span = static_cast<double>(ref_.stations[k + m] - ref_.stations[k]) * ref_.h;
      // A quintic shift of dd over `span` bends by up to 5.7735 dd / span^2 beyond the reference:
      // shifts that must exceed the curvature limit are not even sampled.
      const double bend =
          (checker_.robot().maxCurvature() + ref_.station_max_kappa[k]) * span * span / 5.7735;
      const double max_shift = std::min(o_.max_lateral_rate * span, bend);
      const int reach = static_cast<int>(std::floor(max_shift / o_.lateral_step + 1e-9));
      const bool last = k + m + 1 == ref_.stations.size();
      for (int jj = std::max(0, j - reach); jj <= std::min(lateralCount() - 1, j + reach); ++jj) {
        if (last && jj != offsets_) continue;  // end on the reference
        const double c = cachedEdgeCost(k, k + m, j, jj);
        if (std::isfinite(c)) f(id(k + m, jj), c);
      }
    }
  }

  /// edgeCost, remembered: ARA*'s later iterations expand the same states again.
  double cachedEdgeCost(std::size_t ka, std::size_t kb, int ja, int jb) const {
    const std::uint64_t key = (static_cast<std::uint64_t>(ka) << 40) |
                              (static_cast<std::uint64_t>(kb - ka) << 32) |
                              (static_cast<std::uint64_t>(ja) << 16) | static_cast<std::uint64_t>(jb);
    const auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    const double c = edgeCost(ka, kb, offset(ja), offset(jb), nullptr);
    cache_.emplace(key, c);
    return c;
  }

  /// Cost of the transition, +inf if infeasible; appends the poses (without the first) to `out`.
  double edgeCost(std::size_t ka, std::size_t kb, double da, double db,
                  std::vector<TrajectoryPoint>* out) const {
    const std::size_t ia = ref_.stations[ka];
    const std::size_t ib = ref_.stations[kb];
    const RobotModel& robot = checker_.robot();
    const CostMap& map = checker_.map();
    auto lateralAt = [&](double t) { return da + (db - da) * t * t * t * (10.0 + t * (-15.0 + 6.0 * t)); };
    double cost = 0.0;
    Vec2 prev_pos;
    double prev_yaw = 0.0;
    std::vector<TrajectoryPoint> pts;
    pts.reserve(ib - ia + 1);
    // From the robot's projection (the reference's first sample) the path may start inside the
    // padding.
    std::optional<MarginExit> margin;
    if (ia == 0 && stretch_.from_robot) margin.emplace(checker_);
    const double factor = stretch_.factor(robot);
    for (std::size_t i = ia; i <= ib; ++i) {
      const auto& r = ref_.samples[i];
      const double t = static_cast<double>(i - ia) / static_cast<double>(ib - ia);
      const double d = lateralAt(t);
      TrajectoryPoint p;
      p.x = r.x - std::sin(r.yaw) * d;
      p.y = r.y + std::cos(r.yaw) * d;
      if (i > ia) {
        const Vec2 pos{p.x, p.y};
        p.yaw = std::atan2(p.y - prev_pos.y(), p.x - prev_pos.x());
        const double ds = (pos - prev_pos).norm();
        if (ds < 1e-9) return std::numeric_limits<double>::infinity();
        p.kappa = normalizeAngle(p.yaw - prev_yaw) / ds;
        if (i > ia + 1 && std::abs(p.kappa) > robot.maxCurvature() * 1.05)
          return std::numeric_limits<double>::infinity();
        const Pose2 pose = stretch_.body(p);
        if (margin ? margin->blocked(pose) : checker_.inCollision(pose))
          return std::numeric_limits<double>::infinity();
        const CellIndex c = map.worldToCell(p.x, p.y);
        const double v =
            std::min(stretch_.cap(robot, p.kappa), robot.terrainSpeed(map.at(c.i, c.j), checker_.policy()));
        if (!(v > 0.0)) return std::numeric_limits<double>::infinity();
        cost += factor * ds / v + o_.deviation_weight * std::abs(d) * ds;
        prev_yaw = p.yaw;
      } else {
        // The first heading follows the reference with the transition's slope (zero at the ends).
        p.yaw = r.yaw;
        prev_yaw = r.yaw;
      }
      prev_pos = {p.x, p.y};
      pts.push_back(p);
    }
    if (out != nullptr) out->insert(out->end(), pts.begin() + 1, pts.end());
    return cost;
  }

 private:
  const Reference& ref_;
  const CollisionChecker& checker_;
  const RepairOptions& o_;
  Stretch stretch_;
  int offsets_;
  mutable std::unordered_map<std::uint64_t, double> cache_;
};

RepairOutcome repairStretch(const Trajectory& reference, const CollisionChecker& checker,
                            const RepairOptions& options, const StopCondition& stop, const Stretch& stretch) {
  RepairOutcome out;
  if (reference.size() < 2 || reference.length() < 1e-6) return out;
  const Reference ref =
      sampleReference(reference, checker, stretch, options.station_spacing, options.approach_distance,
                      options.rejoin_distance, checker.map().resolution() * 0.5);
  if (ref.stations.size() < 2) return out;
  RepairGraph graph(ref, checker, options, stretch);
  AraStar ara;
  out.search = ara.search(graph, graph.start(), options.search, stop);
  if (!out.search.found) return out;
  // Before the window the reference is kept as it is.
  std::vector<TrajectoryPoint> pts(
      ref.samples.begin(), ref.samples.begin() + static_cast<std::ptrdiff_t>(ref.stations.front()) + 1);
  pts.front().v = pts.front().t = 0.0;
  for (std::size_t k = 0; k + 1 < out.search.path.size(); ++k) {
    const auto a = out.search.path[k];
    const auto b = out.search.path[k + 1];
    (void)graph.edgeCost(graph.station(a), graph.station(b), graph.offset(graph.lateral(a)),
                         graph.offset(graph.lateral(b)), &pts);
  }
  // Past the window the reference is kept as it is.
  pts.insert(pts.end(), ref.samples.begin() + static_cast<std::ptrdiff_t>(ref.stations.back()) + 1,
             ref.samples.end());
  out.path = Trajectory(std::move(pts));
  out.path.recomputeArcLength();
  // Headings of the mapped samples are chord directions; recompute curvature on arc length.
  out.path.recomputeCurvature();
  out.found = true;
  return out;
}

RepairOutcome rejoinStretch(const Trajectory& reference, const Trajectory& detour,
                            const CollisionChecker& checker, const RepairOptions& options,
                            const StopCondition& stop, const Stretch& stretch) {
  RepairOutcome out;
  if (reference.size() < 2 || detour.size() < 2 || !(options.detour_rejoin_distance > 0.0)) return out;
  const double h = checker.map().resolution() * 0.5;
  const Samples ref = sampleEvery(reference, h);
  const auto [first_collision, last_collision] = collidingSpan(ref.points, checker, stretch);
  if (first_collision >= ref.points.size()) return out;  // nothing to get round
  const RobotModel& robot = checker.robot();
  const double max_kappa = robot.maxCurvature();
  const double s_clear = ref.points[last_collision].s;
  const double ref_length = ref.points.back().s;

  // Candidate ends Q on the reference every metre past its last collision; starts P on the detour
  // every metre, each with its offset from the reference and the offset's integral so far.
  constexpr double kSpacing = 1.0;
  constexpr double kMinChord = 2.0;
  constexpr double kMaxChord = 25.0;
  constexpr std::array<double, 3> kTangentScales{0.75, 1.0, 1.25};
  std::vector<TrajectoryPoint> ends;
  const double last_end = s_clear + options.detour_rejoin_distance + 1e-9;
  for (double s = s_clear + kSpacing; s < ref_length + kSpacing && s <= last_end; s += kSpacing)
    ends.push_back(reference.interpolateAtArcLength(std::min(s, ref_length)));
  struct Start {
    TrajectoryPoint point;
    double offset = 0.0;
    double offset_integral = 0.0;  ///< m x m of offset from the detour's start to here
  };
  std::vector<Start> starts;
  const double last_start = std::min(detour.length(), s_clear + options.detour_rejoin_distance + kMaxChord);
  double integral = 0.0;
  for (double s = kSpacing; s <= last_start + 1e-9; s += kSpacing) {
    Start st;
    st.point = detour.interpolateAtArcLength(s);
    st.offset = distanceToPolyline(reference, st.point.position());
    integral += st.offset * kSpacing;
    st.offset_integral = integral;
    starts.push_back(st);
  }

  struct Candidate {
    double score;
    std::size_t start;
    std::size_t end;
    double scale;
  };
  std::vector<Candidate> candidates;
  constexpr int kCoarseSamples = 24;
  for (std::size_t a = 0; a < starts.size(); ++a) {
    const TrajectoryPoint& p = starts[a].point;
    for (std::size_t b = 0; b < ends.size(); ++b) {
      const TrajectoryPoint& q = ends[b];
      const double chord = std::hypot(q.x - p.x, q.y - p.y);
      if (chord < kMinChord || chord > kMaxChord) continue;
      for (const double k : kTangentScales) {
        const QuinticConnector c(p, q, k * chord);
        bool feasible = true;
        double length = 0.0;
        Vec2 prev = c.at(0.0);
        for (int i = 1; i <= kCoarseSamples && feasible; ++i) {
          const double u = static_cast<double>(i) / kCoarseSamples;
          feasible = std::abs(c.curvature(u)) <= max_kappa;
          const Vec2 x = c.at(u);
          length += (x - prev).norm();
          prev = x;
        }
        if (!feasible) continue;
        // The lattice's cost, estimated: the length at full speed plus the weighted offset from
        // the reference (the connector's as a ramp down to zero at Q).
        const double duration = (p.s + length + ref_length - q.s) / robot.max_speed;
        const double offset = starts[a].offset_integral + 0.5 * starts[a].offset * length;
        candidates.push_back({duration + options.deviation_weight * offset, a, b, k * chord});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& x, const Candidate& y) { return x.score < y.score; });

  std::vector<TrajectoryPoint> connector;
  std::size_t checked = 0;
  for (const Candidate& cand : candidates) {
    if ((++checked & 63U) == 0 && stop.check(0, true) != StopReason::kNone) return out;
    const TrajectoryPoint& p = starts[cand.start].point;
    const TrajectoryPoint& q = ends[cand.end];
    const QuinticConnector c(p, q, cand.scale);
    const auto n = static_cast<std::size_t>(std::ceil(cand.scale * 1.5 / h));
    connector.clear();
    bool ok = true;
    for (std::size_t i = 1; i < n && ok; ++i) {
      const double u = static_cast<double>(i) / static_cast<double>(n);
      const Vec2 x = c.at(u);
      const Vec2 v = c.velocity(u);
      TrajectoryPoint pt;
      pt.x = x.x();
      pt.y = x.y();
      pt.yaw = std::atan2(v.y(), v.x());
      ok = std::abs(c.curvature(u)) <= max_kappa * 1.05;
      connector.push_back(pt);
    }
    // Every eighth pose first: most connectors that collide are found at a fraction of the checks.
    constexpr std::size_t kStride = 8;
    for (std::size_t offset = 0; offset < kStride && ok; ++offset) {
      for (std::size_t i = offset; i < connector.size() && ok; i += kStride)
        ok = !checker.inCollision(stretch.body(connector[i]));
    }
    if (!ok) continue;
    std::vector<TrajectoryPoint> pts;
    for (double s = 0.0; s < p.s - 1e-9; s += h) pts.push_back(detour.interpolateAtArcLength(s));
    pts.push_back(p);
    pts.insert(pts.end(), connector.begin(), connector.end());
    pts.push_back(q);
    for (const auto& r : reference.points)
      if (r.s > q.s + 1e-9) pts.push_back(r);
    for (auto& pt : pts) pt.v = pt.t = 0.0;
    out.path = Trajectory(std::move(pts));
    out.path.recomputeArcLength();
    out.path.recomputeCurvature();
    out.found = true;
    return out;
  }
  return out;
}

/// A trajectory that changes direction, cut into its motion segments, each as a stretch driven
/// forwards in its frame of travel, so the forward machinery above repairs one of them.
struct SegmentedPath {
  const Trajectory& path;
  std::vector<Trajectory::Segment> segments;

  explicit SegmentedPath(const Trajectory& p) : path(p), segments(p.segments()) {}
  /// Segment k's points (s from 0) with their headings along the way the robot travels.
  [[nodiscard]] Trajectory travelFrame(std::size_t k) const {
    const auto& seg = segments[k];
    Trajectory out(
        std::vector<TrajectoryPoint>(path.points.begin() + static_cast<std::ptrdiff_t>(seg.first),
                                     path.points.begin() + static_cast<std::ptrdiff_t>(seg.last) + 1));
    const double s0 = out.points.front().s;
    for (auto& p : out.points) {
      p.s -= s0;
      p.t = 0.0;
      p.v = 0.0;
      p.direction = Direction::kForward;
      if (seg.direction == Direction::kReverse) p.yaw = normalizeAngle(p.yaw + std::numbers::pi);
    }
    return out;
  }
  [[nodiscard]] Stretch stretch(std::size_t k) const {
    return {segments[k].direction == Direction::kReverse, segments[k].first == 0};
  }
  /// The index of the one segment whose poses collide (drives only), or nullopt when none does,
  /// several do, or a turn in place does (a window that holds a cusp or a turn is not repaired:
  /// `cannot` says so).
  [[nodiscard]] std::optional<std::size_t> collidingSegment(const CollisionChecker& checker, double h,
                                                            std::string& cannot) const {
    std::optional<std::size_t> found;
    MarginExit margin(checker);
    const double yaw_step = h / std::max(1e-3, checker.robot().circumscribedRadius());
    for (std::size_t k = 0; k < segments.size(); ++k) {
      const Trajectory dense = densifyTurns(
          Trajectory(std::vector<TrajectoryPoint>(
                         path.points.begin() + static_cast<std::ptrdiff_t>(segments[k].first),
                         path.points.begin() + static_cast<std::ptrdiff_t>(segments[k].last) + 1))
              .resampled(h),
          yaw_step);
      bool hit = false;
      for (const auto& p : dense.points) hit = margin.blocked(p.pose()) || hit;
      if (!hit) continue;
      if (segments[k].direction == Direction::kTurnInPlace) {
        cannot = "a turn in place of the reference collides";
        return std::nullopt;
      }
      if (found) {
        cannot = "the reference collides on both sides of a cusp";
        return std::nullopt;
      }
      found = k;
    }
    return found;
  }
};

/// `repaired` (a travel-frame stretch that replaces segment k of `whole`), back in the body
/// frame with k's direction, between the points of `whole` before and after segment k.
Trajectory spliceSegment(const SegmentedPath& whole, std::size_t k, Trajectory repaired,
                         std::size_t keep_after) {
  const auto& seg = whole.segments[k];
  std::vector<TrajectoryPoint> pts(whole.path.points.begin(),
                                   whole.path.points.begin() + static_cast<std::ptrdiff_t>(seg.first));
  for (auto& p : repaired.points) {
    if (seg.direction == Direction::kReverse) p.yaw = normalizeAngle(p.yaw + std::numbers::pi);
    p.direction = seg.direction;
  }
  if (!pts.empty()) repaired.points.front().direction = pts.back().direction;
  pts.insert(pts.end(), repaired.points.begin(), repaired.points.end());
  pts.insert(pts.end(), whole.path.points.begin() + static_cast<std::ptrdiff_t>(keep_after),
             whole.path.points.end());
  if (seg.first == 0 && !pts.empty()) pts.front().direction = seg.direction;
  for (auto& p : pts) p.v = p.t = p.omega = 0.0;
  Trajectory out(std::move(pts));
  out.recomputeArcLength();
  out.recomputeCurvature();
  return out;
}

}  // namespace

RepairOutcome repairAlongReference(const Trajectory& reference, const CollisionChecker& checker,
                                   const RepairOptions& options, const StopCondition& stop) {
  if (reference.forwardOnly()) return repairStretch(reference, checker, options, stop, Stretch{});
  // A reference that changes direction: only the one drive segment that collides is repaired.
  const SegmentedPath whole(reference);
  RepairOutcome out;
  const auto k = whole.collidingSegment(checker, checker.map().resolution() * 0.5, out.cannot);
  if (!k) return out;
  RepairOutcome part = repairStretch(whole.travelFrame(*k), checker, options, stop, whole.stretch(*k));
  if (!part.found) return part;
  part.path = spliceSegment(whole, *k, std::move(part.path), whole.segments[*k].last + 1);
  return part;
}

RepairOutcome rejoinFromDetour(const Trajectory& reference, const Trajectory& detour,
                               const CollisionChecker& checker, const RepairOptions& options,
                               const StopCondition& stop) {
  if (reference.forwardOnly() && detour.forwardOnly())
    return rejoinStretch(reference, detour, checker, options, stop, Stretch{});
  // The collision lies in one drive segment of the reference; the detour joins it from one of its
  // own segments driven the same way, the detour kept point for point up to there and the
  // reference after the join.
  RepairOutcome out;
  const SegmentedPath ref(reference);
  const auto k = ref.collidingSegment(checker, checker.map().resolution() * 0.5, out.cannot);
  if (!k) return out;
  const Direction way = ref.segments[*k].direction;
  const SegmentedPath det(detour);
  const Trajectory ref_part = ref.travelFrame(*k);
  for (std::size_t d = 0; d < det.segments.size(); ++d) {
    if (det.segments[d].direction != way) continue;
    Stretch stretch = ref.stretch(*k);
    stretch.from_robot = stretch.from_robot && det.segments[d].first == 0;
    RepairOutcome joined = rejoinStretch(ref_part, det.travelFrame(d), checker, options, stop, stretch);
    if (!joined.found) continue;
    // The detour's points before segment d, the join (in segment d's way), the reference after k.
    std::vector<TrajectoryPoint> pts(
        detour.points.begin(), detour.points.begin() + static_cast<std::ptrdiff_t>(det.segments[d].first));
    for (auto& p : joined.path.points) {
      if (way == Direction::kReverse) p.yaw = normalizeAngle(p.yaw + std::numbers::pi);
      p.direction = way;
    }
    if (!pts.empty()) joined.path.points.front().direction = pts.back().direction;
    pts.insert(pts.end(), joined.path.points.begin(), joined.path.points.end());
    pts.insert(pts.end(), reference.points.begin() + static_cast<std::ptrdiff_t>(ref.segments[*k].last) + 1,
               reference.points.end());
    if (!pts.empty() && det.segments[d].first == 0) pts.front().direction = way;
    for (auto& p : pts) p.v = p.t = p.omega = 0.0;
    out.path = Trajectory(std::move(pts));
    out.path.recomputeArcLength();
    out.path.recomputeCurvature();
    out.found = true;
    out.search = std::move(joined.search);
    return out;
  }
  out.cannot = "no segment of the detour drives the way the colliding stretch does and joins it";
  return out;
}

}  // namespace tseasl

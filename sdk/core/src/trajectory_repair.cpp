#include "tseasl/core/trajectory_repair.hpp"

#include <algorithm>
#include <cmath>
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
  }
  return out.str();
}

namespace {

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
                          double station_spacing, double approach, double rejoin, double h) {
  Reference ref;
  ref.h = h;
  const double length = reference.length();
  const auto n = static_cast<std::size_t>(std::ceil(length / h));
  const double step = length / static_cast<double>(std::max<std::size_t>(1, n));
  ref.h = step;
  for (std::size_t i = 0; i <= n; ++i)
    ref.samples.push_back(reference.interpolateAtArcLength(static_cast<double>(i) * step));
  std::size_t first_collision = n + 1;
  std::size_t last_collision = 0;
  MarginExit margin(checker);
  for (std::size_t i = 0; i <= n; ++i) {
    if (margin.blocked(ref.samples[i].pose())) {
      first_collision = std::min(first_collision, i);
      last_collision = i;
    }
  }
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

class RepairGraph {
 public:
  RepairGraph(const Reference& ref, const CollisionChecker& checker, const RepairOptions& o)
      : ref_(ref),
        checker_(checker),
        o_(o),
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
    if (ia == 0) margin.emplace(checker_);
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
        const Pose2 pose{p.x, p.y, p.yaw};
        if (margin ? margin->blocked(pose) : checker_.inCollision(pose))
          return std::numeric_limits<double>::infinity();
        const CellIndex c = map.worldToCell(p.x, p.y);
        const double v = std::min(robot.curvatureSpeedCap(p.kappa),
                                  robot.terrainSpeed(map.at(c.i, c.j), checker_.policy()));
        if (!(v > 0.0)) return std::numeric_limits<double>::infinity();
        cost += ds / v + o_.deviation_weight * std::abs(d) * ds;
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
  int offsets_;
  mutable std::unordered_map<std::uint64_t, double> cache_;
};

}  // namespace

RepairOutcome repairAlongReference(const Trajectory& reference, const CollisionChecker& checker,
                                   const RepairOptions& options, const StopCondition& stop) {
  RepairOutcome out;
  if (reference.size() < 2 || reference.length() < 1e-6) return out;
  const Reference ref =
      sampleReference(reference, checker, options.station_spacing, options.approach_distance,
                      options.rejoin_distance, checker.map().resolution() * 0.5);
  if (ref.stations.size() < 2) return out;
  RepairGraph graph(ref, checker, options);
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

}  // namespace tseasl

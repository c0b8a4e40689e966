#include "tseasl/core/lattice.hpp"

#include "tseasl/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <queue>
#include <sstream>
#include <tuple>

namespace tseasl {

namespace {
constexpr std::array<std::array<int, 2>, 4> kQuadrant = {{{1, 0}, {2, 1}, {1, 1}, {1, 2}}};

std::array<int, 2> rotateQuarter(std::array<int, 2> v, int turns) {
  for (int t = 0; t < ((turns % 4) + 4) % 4; ++t) v = {-v[1], v[0]};
  return v;
}

int wrapHeading(int k) {
  return ((k % kNumHeadings) + kNumHeadings) % kNumHeadings;
}
}  // namespace

std::array<int, 2> HeadingSet::vector(int k) {
  k = wrapHeading(k);
  return rotateQuarter(kQuadrant[static_cast<std::size_t>(k % 4)], k / 4);
}

double HeadingSet::angle(int k) {
  const auto v = vector(k);
  return std::atan2(static_cast<double>(v[1]), static_cast<double>(v[0]));
}

int HeadingSet::nearest(double yaw) {
  int best = 0;
  double best_d = 10.0;
  for (int k = 0; k < kNumHeadings; ++k) {
    const double d = angleDistance(angle(k), yaw);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

int HeadingSet::exact(double yaw, double tol) {
  const int k = nearest(yaw);
  return angleDistance(angle(k), yaw) <= tol ? k : -1;
}

std::string ControlSetOptions::validate() const {
  std::ostringstream out;
  if (turn_max_bins < 1 || turn_max_bins > kNumHeadings / 2) {
    out << "turn_in_place_max_bins must be between 1 and " << kNumHeadings / 2 << ", got " << turn_max_bins;
  } else if (!(reverse_max_length >= 0.0)) {
    out << "reverse_max_length must not be negative, got " << reverse_max_length;
  } else if (!(lattice_spacing > 0.0 && std::isfinite(lattice_spacing))) {
    out << "lattice_spacing must be positive, got " << lattice_spacing;
  } else if (!(max_length >= lattice_spacing * std::sqrt(5.0))) {
    out << "max_primitive_length must be at least sqrt(5) x lattice_spacing = "
        << lattice_spacing * std::sqrt(5.0) << " m so that every heading has a straight move, got "
        << max_length;
  } else if (!(min_turning_radius > 0.0 && std::isfinite(min_turning_radius))) {
    out << "min_turning_radius must be positive, got " << min_turning_radius;
  } else if (max_heading_change < 1 || max_heading_change > 4) {
    out << "max_heading_change must be between 1 and 4 bins, got " << max_heading_change;
  } else if (!(pruning_factor >= 1.0 && pruning_factor <= 2.0)) {
    out << "pruning_factor must be in [1, 2], got " << pruning_factor;
  }
  return out.str();
}

std::vector<Primitive::Sample> Primitive::sample(int count, double lattice_spacing) const {
  std::vector<Sample> out;
  out.reserve(static_cast<std::size_t>(count) + 1);
  if (direction == Direction::kTurnInPlace) {
    const double yaw0 = HeadingSet::angle(start_heading);
    for (int k = 0; k <= count; ++k)
      out.push_back({{0.0, 0.0, normalizeAngle(yaw0 + turn * k / count)}, 0.0, 0.0});
    out.back().pose.yaw = HeadingSet::angle(end_heading);
    return out;
  }
  if (direction == Direction::kReverse) {
    // The forward primitive of the opposite heading, with the body turned round.
    Primitive forward = *this;
    forward.direction = Direction::kForward;
    forward.start_heading = wrapHeading(start_heading + kNumHeadings / 2);
    forward.end_heading = wrapHeading(end_heading + kNumHeadings / 2);
    out = forward.sample(count, lattice_spacing);
    for (auto& p : out) p.pose.yaw = normalizeAngle(p.pose.yaw + std::numbers::pi);
    out.back().pose.yaw = HeadingSet::angle(end_heading);
    return out;
  }
  const double c0 = std::cos(canonical_yaw);
  const double s0 = std::sin(canonical_yaw);
  for (const auto& sp : spiral.sample(count)) {
    // Spiral frame -> canonical heading.
    double x = c0 * sp.pose.x - s0 * sp.pose.y;
    double y = s0 * sp.pose.x + c0 * sp.pose.y;
    double yaw = canonical_yaw + sp.pose.yaw;
    double kappa = sp.kappa;
    if (mirror) {  // about y = x
      std::swap(x, y);
      yaw = std::numbers::pi / 2.0 - yaw;
      kappa = -kappa;
    }
    for (int t = 0; t < quarter_turns; ++t) {
      const double nx = -y;
      y = x;
      x = nx;
      yaw += std::numbers::pi / 2.0;
    }
    out.push_back({{x, y, normalizeAngle(yaw)}, kappa, sp.s});
  }
  // Land exactly on the end lattice state: only a rounding correction (the solver's residual is
  // below 1e-7 m and the sampling's below 1e-6 m); anything larger is a bug worth stopping for.
  const Pose2 end{dx * lattice_spacing, dy * lattice_spacing, HeadingSet::angle(end_heading)};
  if ((out.back().pose.position() - end.position()).norm() > 1e-5 ||
      angleDistance(out.back().pose.yaw, end.yaw) > 1e-5) {
    throw Error("primitive does not end on its lattice state");
  }
  out.back().pose = end;
  return out;
}

ControlSet ControlSet::generate(const ControlSetOptions& options) {
  if (auto problem = options.validate(); !problem.empty()) throw Error("control set: " + problem);
  ControlSet set;
  set.options_ = options;
  const double spacing = options.lattice_spacing;
  const double kappa_max = 1.0 / options.min_turning_radius;
  const int reach = static_cast<int>(std::floor(options.max_length / spacing));

  // Candidates from the three canonical headings 0, atan(1/2) and pi/4.
  std::vector<Primitive> candidates;
  for (int c = 0; c < 3; ++c) {
    const double yaw0 = HeadingSet::angle(c);
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dx = -reach; dx <= reach; ++dx) {
        const double ex = dx * spacing;
        const double ey = dy * spacing;
        const double dist = std::hypot(ex, ey);
        if (dist < 1e-9 || dist > options.max_length) continue;
        // Local frame of the start heading: only forward moves.
        const double lx = std::cos(yaw0) * ex + std::sin(yaw0) * ey;
        const double ly = -std::sin(yaw0) * ex + std::cos(yaw0) * ey;
        if (lx <= 0.0 || std::abs(std::atan2(ly, lx)) > std::numbers::pi / 3.0) continue;
        for (int dk = -options.max_heading_change; dk <= options.max_heading_change; ++dk) {
          const int ke = wrapHeading(c + dk);
          const double dyaw = normalizeAngle(HeadingSet::angle(ke) - yaw0);
          const auto spiral = solveSpiral(lx, ly, dyaw);
          if (!spiral || spiral->sf > options.max_length || spiral->sf > 1.5 * dist) continue;
          double kmax = 0.0;
          for (int k = 0; k <= 100; ++k)
            kmax = std::max(kmax, std::abs(spiral->curvature(spiral->sf * k / 100.0)));
          if (kmax > kappa_max + 1e-9) continue;
          Primitive p;
          p.start_heading = c;
          p.end_heading = ke;
          p.dx = dx;
          p.dy = dy;
          p.length = spiral->sf;
          p.max_abs_curvature = kmax;
          p.spiral = *spiral;
          p.canonical_yaw = yaw0;
          candidates.push_back(p);
        }
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Primitive& a, const Primitive& b) { return a.length < b.length; });

  // All headings a canonical primitive maps to, with the transform for each.
  auto transforms = [](const Primitive& p) {
    std::vector<Primitive> out;
    for (int turns = 0; turns < 4; ++turns) {
      for (int mirrored = 0; mirrored < 2; ++mirrored) {
        if (mirrored == 1 && p.start_heading != 1) continue;  // headings 3, 7, 11, 15
        Primitive q = p;
        q.mirror = mirrored == 1;
        q.quarter_turns = turns;
        std::array<int, 2> d{p.dx, p.dy};
        int ks = p.start_heading;
        int ke = p.end_heading;
        if (q.mirror) {
          d = {d[1], d[0]};
          ks = wrapHeading(4 - ks);
          ke = wrapHeading(4 - ke);
        }
        d = rotateQuarter(d, turns);
        q.dx = d[0];
        q.dy = d[1];
        q.start_heading = wrapHeading(ks + 4 * turns);
        q.end_heading = wrapHeading(ke + 4 * turns);
        out.push_back(q);
      }
    }
    return out;
  };

  // Pivtoraiko-Kelly pruning: keep a candidate only if the primitives kept so far (all shorter)
  // cannot reach its end state within pruning_factor x its length.
  auto reproducible = [&](const Primitive& p) {
    using Key = std::tuple<int, int, int>;
    const double bound = options.pruning_factor * p.length + 1e-9;
    std::map<Key, double> best;
    using Entry = std::pair<double, Key>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
    const Key start{0, 0, p.start_heading};
    const Key goal{p.dx, p.dy, p.end_heading};
    best[start] = 0.0;
    open.push({0.0, start});
    while (!open.empty()) {
      const auto [g, key] = open.top();
      open.pop();
      if (g > best[key]) continue;
      if (key == goal) return true;
      const auto [x, y, k] = key;
      for (const auto& q : set.by_heading_[static_cast<std::size_t>(k)]) {
        const double ng = g + q.length;
        if (ng > bound) continue;
        const Key next{x + q.dx, y + q.dy, q.end_heading};
        auto it = best.find(next);
        if (it == best.end() || ng < it->second) {
          best[next] = ng;
          open.push({ng, next});
        }
      }
    }
    return false;
  };

  for (const auto& cand : candidates) {
    if (reproducible(cand)) continue;
    for (auto& q : transforms(cand)) {
      auto& list = set.by_heading_[static_cast<std::size_t>(q.start_heading)];
      list.push_back(q);
    }
  }
  set.addSkidSteerMotions();
  return set;
}

void ControlSet::addSkidSteerMotions() {
  const auto forward = by_heading_;  // the pruned forward set of every heading
  for (int k = 0; k < kNumHeadings; ++k) {
    auto& list = by_heading_[static_cast<std::size_t>(k)];
    if (options_.reverse) {
      // Driving backwards from heading k is driving forwards at k + 8 with the body turned round.
      for (Primitive q : forward[static_cast<std::size_t>(wrapHeading(k + kNumHeadings / 2))]) {
        if (q.length > options_.reverse_max_length + 1e-9) continue;
        q.direction = Direction::kReverse;
        q.start_heading = k;
        q.end_heading = wrapHeading(q.end_heading + kNumHeadings / 2);
        list.push_back(q);
      }
    }
    if (options_.turn_in_place) {
      for (int d = 1; d <= options_.turn_max_bins; ++d) {
        for (const int sense : {1, -1}) {
          if (d == kNumHeadings / 2 && sense < 0) continue;  // half a turn once (anticlockwise)
          Primitive q;
          q.direction = Direction::kTurnInPlace;
          q.start_heading = k;
          q.end_heading = wrapHeading(k + sense * d);
          double turn = normalizeAngle(HeadingSet::angle(q.end_heading) - HeadingSet::angle(k));
          if (d == kNumHeadings / 2) turn = std::numbers::pi;
          q.turn = turn;
          list.push_back(q);
        }
      }
    }
  }
}

std::size_t ControlSet::size() const {
  std::size_t n = 0;
  for (const auto& v : by_heading_) n += v.size();
  return n;
}

int cellsPerLatticeStep(double lattice_spacing, double resolution) {
  if (!(resolution > 0.0) || !(lattice_spacing > 0.0)) return -1;
  const double ratio = lattice_spacing / resolution;
  const double rounded = std::round(ratio);
  if (rounded < 1.0 || std::abs(ratio - rounded) > 1e-6 * std::max(1.0, ratio)) return -1;
  return static_cast<int>(rounded);
}

std::string latticeStepProblem(double lattice_spacing, double resolution) {
  const int cells = cellsPerLatticeStep(lattice_spacing, resolution);
  std::ostringstream out;
  if (cells < 1) {
    out << "lattice_spacing " << lattice_spacing << " m is not a whole number of map cells at resolution "
        << resolution << " m";
  } else if (cells > kMaxCellsPerLatticeStep) {
    out << "resolution " << resolution << " m is too fine for lattice_spacing " << lattice_spacing
        << " m: " << cells << " cells per lattice step, at most " << kMaxCellsPerLatticeStep
        << " (a coarser map, or a smaller lattice_spacing)";
  }
  return out.str();
}

MotionTable::MotionTable(const ControlSet& controls, const RobotModel& robot, double resolution)
    : resolution_(resolution),
      cells_per_step_(tseasl::cellsPerLatticeStep(controls.options().lattice_spacing, resolution)) {
  if (auto problem = latticeStepProblem(controls.options().lattice_spacing, resolution); !problem.empty())
    throw Error(problem);
  const double spacing = controls.options().lattice_spacing;
  for (int k = 0; k < kNumHeadings; ++k) {
    start_footprint_[static_cast<std::size_t>(k)] =
        footprintCells(robot.footprint, {0.0, 0.0, HeadingSet::angle(k)}, resolution);
  }
  for (int k = 0; k < kNumHeadings; ++k) {
    for (const auto& prim : controls.forHeading(k)) {
      Motion m = makeMotion(prim.sample(sampleCount(prim, robot, resolution), spacing), prim.length, robot,
                            resolution, prim.direction);
      m.end_heading = prim.end_heading;
      m.dx = prim.dx;
      m.dy = prim.dy;
      m.end_di = prim.dx * cells_per_step_;
      m.end_dj = prim.dy * cells_per_step_;
      by_heading_[static_cast<std::size_t>(k)].push_back(std::move(m));
    }
  }
}

int sampleCount(const Primitive& primitive, const RobotModel& robot, double resolution) {
  if (primitive.direction == Direction::kTurnInPlace) {
    const double step = kTurnSampleShift * resolution / std::max(1e-3, robot.circumscribedRadius());
    return std::max(1, static_cast<int>(std::ceil(std::abs(primitive.turn) / step)));
  }
  return std::max(1, static_cast<int>(std::ceil(primitive.length / (resolution * 0.5))));
}

Motion makeMotion(std::vector<Primitive::Sample> poses, double length, const RobotModel& robot,
                  double resolution, Direction direction) {
  Motion m;
  m.length = length;
  m.poses = std::move(poses);
  m.direction = direction;
  const bool turn = direction == Direction::kTurnInPlace;
  if (direction == Direction::kReverse) m.cost_factor = static_cast<float>(robot.reverse.cost_factor);
  if (turn) {
    double angle = 0.0;
    for (std::size_t k = 1; k < m.poses.size(); ++k)
      angle += std::abs(normalizeAngle(m.poses[k].pose.yaw - m.poses[k - 1].pose.yaw));
    m.turn_duration = static_cast<float>(robot.turnInPlaceDuration(angle));
  }
  auto cellOf = [resolution](double v) { return static_cast<int>(std::floor(v / resolution + 0.5)); };
  const auto count = static_cast<double>(m.poses.size() - 1);
  const double ds = length / std::max(1.0, count);
  // Union of the footprints along the motion, in a flat grid over the motion's bounding box.
  double lo_x = 0.0, hi_x = 0.0, lo_y = 0.0, hi_y = 0.0;
  for (const auto& p : m.poses) {
    lo_x = std::min(lo_x, p.pose.x);
    hi_x = std::max(hi_x, p.pose.x);
    lo_y = std::min(lo_y, p.pose.y);
    hi_y = std::max(hi_y, p.pose.y);
  }
  const int margin = static_cast<int>(std::ceil(robot.circumscribedRadius() / resolution)) + 2;
  const int gi0 = cellOf(lo_x) - margin;
  const int gj0 = cellOf(lo_y) - margin;
  const int gw = cellOf(hi_x) - gi0 + margin + 1;
  const int gh = cellOf(hi_y) - gj0 + margin + 1;
  std::vector<std::uint8_t> covered(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh), 0);
  auto slot = [&](int i, int j) -> std::uint8_t& {
    return covered[static_cast<std::size_t>(j - gj0) * static_cast<std::size_t>(gw) +
                   static_cast<std::size_t>(i - gi0)];
  };
  // A turn's samples are a step of `yaw_step` apart: between two of them every point of the
  // footprint stays within half its arc, R yaw_step / 2, of where it is at one of them, so the
  // footprint grown by that much at every sample covers the whole sweep.
  std::vector<Vec2> swept = robot.footprint;
  if (turn && m.poses.size() > 1) {
    const double yaw_step = std::abs(normalizeAngle(m.poses[1].pose.yaw - m.poses[0].pose.yaw));
    swept = offsetConvexPolygon(robot.footprint, 0.5 * robot.circumscribedRadius() * yaw_step);
  }
  for (std::size_t s = 0; s < m.poses.size(); ++s) {
    const auto& p = m.poses[s];
    // A turn in place stays in its cell: one centre-line sample (for the distance-field test) that
    // covers no distance.
    if (s > 0 && !(turn && s > 1)) {
      const double cap = direction == Direction::kReverse ? robot.reverseSpeedCap(p.kappa)
                         : turn                           ? robot.max_speed
                                                          : robot.curvatureSpeedCap(p.kappa);
      m.samples.push_back({static_cast<std::int16_t>(cellOf(p.pose.x)),
                           static_cast<std::int16_t>(cellOf(p.pose.y)), static_cast<float>(turn ? 0.0 : ds),
                           static_cast<float>(1.0 / cap), static_cast<float>(cap)});
    }
    for (const auto& c : footprintCells(swept, p.pose, resolution)) slot(c.i, c.j) = 1;
  }
  const auto start_cells = footprintCells(robot.footprint, m.poses.front().pose, resolution);
  for (const auto& c : start_cells) slot(c.i, c.j) = 0;
  m.min_di = m.max_di = m.min_dj = m.max_dj = 0;
  auto extend = [&m](int i, int j) {
    m.min_di = std::min(m.min_di, i);
    m.max_di = std::max(m.max_di, i);
    m.min_dj = std::min(m.min_dj, j);
    m.max_dj = std::max(m.max_dj, j);
  };
  for (int j = gj0; j < gj0 + gh; ++j) {
    for (int i = gi0; i < gi0 + gw; ++i) {
      if (slot(i, j) != 0) {
        m.swath.push_back({i, j});
        extend(i, j);
      }
    }
  }
  for (const auto& c : start_cells) extend(c.i, c.j);
  // Summed in motionCost's order, so that it never exceeds motionCost in float arithmetic.
  for (const auto& sample : m.samples) m.free_cost += sample.ds * sample.inv_curvature_cap;
  if (direction == Direction::kReverse) m.free_cost *= m.cost_factor;
  if (turn) m.free_cost = m.turn_duration;
  return m;
}

std::size_t MotionTable::swathCellCount() const {
  std::size_t n = 0;
  for (const auto& v : by_heading_) {
    for (const auto& m : v) n += m.swath.size();
  }
  return n;
}

}  // namespace tseasl

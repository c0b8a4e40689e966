#include "edge_library.hpp"

#include "tseasl/core/error.hpp"
#include "tseasl/core/spiral.hpp"

#include <cmath>
#include <numbers>

namespace tseasl::keasl {

AdaptationSet::AdaptationSet(const std::vector<int>& lateral_cells,
                             const std::vector<int>& longitudinal_cells) {
  for (const int lon : longitudinal_cells) {
    for (const int lat : lateral_cells) {
      if (lat == 0 && lon == 0) zero_ = static_cast<int>(lateral_.size());
      lateral_.push_back(lat);
      longitudinal_.push_back(lon);
    }
  }
  for (int k = 0; k < kNumHeadings; ++k) {
    const double th = HeadingSet::angle(k);
    const CellIndex fwd{static_cast<int>(std::lround(std::cos(th))),
                        static_cast<int>(std::lround(std::sin(th)))};
    const CellIndex left{static_cast<int>(std::lround(-std::sin(th))),
                         static_cast<int>(std::lround(std::cos(th)))};
    for (std::size_t a = 0; a < lateral_.size(); ++a) {
      offsets_[static_cast<std::size_t>(k)].push_back(
          {lateral_[a] * left.i + longitudinal_[a] * fwd.i, lateral_[a] * left.j + longitudinal_[a] * fwd.j});
    }
  }
}

std::vector<Primitive::Sample> connect(const Pose2& start_pose, const Pose2& end_pose, double max_curvature,
                                       double resolution, double* length, bool reverse) {
  if (reverse) {
    // Backwards the robot travels opposite to its heading: the same curve along the way it goes.
    const double pi = std::numbers::pi;
    auto out = connect({start_pose.x, start_pose.y, normalizeAngle(start_pose.yaw + pi)},
                       {end_pose.x, end_pose.y, normalizeAngle(end_pose.yaw + pi)}, max_curvature, resolution,
                       length, false);
    for (auto& p : out) p.pose.yaw = normalizeAngle(p.pose.yaw + pi);
    if (!out.empty()) out.back().pose.yaw = normalizeAngle(end_pose.yaw);
    return out;
  }
  const Pose2& start = start_pose;
  const Pose2& end = end_pose;
  const double c = std::cos(start.yaw);
  const double s = std::sin(start.yaw);
  const double ex = end.x - start.x;
  const double ey = end.y - start.y;
  const double lx = c * ex + s * ey;
  const double ly = -s * ex + c * ey;
  const double dist = std::hypot(lx, ly);
  const auto spiral = solveSpiral(lx, ly, normalizeAngle(end.yaw - start.yaw));
  if (!spiral || spiral->sf > 1.5 * dist + 1e-9) return {};
  for (int k = 0; k <= 64; ++k) {
    if (std::abs(spiral->curvature(spiral->sf * k / 64.0)) > max_curvature + 1e-9) return {};
  }
  const int count = std::max(1, static_cast<int>(std::ceil(spiral->sf / (resolution * 0.5))));
  std::vector<Primitive::Sample> out;
  out.reserve(static_cast<std::size_t>(count) + 1);
  for (const auto& sp : spiral->sample(count)) {
    out.push_back({{start.x + c * sp.pose.x - s * sp.pose.y, start.y + s * sp.pose.x + c * sp.pose.y,
                    normalizeAngle(start.yaw + sp.pose.yaw)},
                   sp.kappa,
                   sp.s});
  }
  if ((out.back().pose.position() - end.position()).norm() > 1e-5) return {};
  out.back().pose = {end.x, end.y, normalizeAngle(end.yaw)};
  *length = spiral->sf;
  return out;
}

namespace {
/// The least duration the search's timing (samples taken in pairs, each pair at the lower cap of
/// its two) can give a motion: a pair of length ds with cap c, entered at v <= max_speed and left
/// at <= c, lasts at least 2 ds / (max_speed + c); terrain only lowers c. Shaved by 1e-4 against
/// float rounding, so it never exceeds the timed duration.
float minCost(const Motion& m, float max_speed) {
  if (m.direction == Direction::kTurnInPlace) return m.turn_duration * (1.0F - 1e-4F);
  const std::size_t n = m.samples.size();
  float t = 0.0F;
  for (std::size_t k = 0; 2 * k < n; ++k) {
    float cap = m.samples[2 * k].curvature_cap;
    float ds = m.samples[2 * k].ds;
    if (2 * k + 1 < n) {
      cap = std::min(cap, m.samples[2 * k + 1].curvature_cap);
      ds += m.samples[2 * k + 1].ds;
    }
    t += 2.0F * ds / (max_speed + std::min(cap, max_speed));
  }
  return m.cost_factor * t * (1.0F - 1e-4F);
}
}  // namespace

EdgeLibrary::EdgeLibrary(const ControlSet& controls, const AdaptationSet& adaptations,
                         const RobotModel& robot, double resolution)
    : controls_(controls),
      adaptations_(adaptations),
      resolution_(resolution),
      cells_per_step_(tseasl::cellsPerLatticeStep(controls.options().lattice_spacing, resolution)) {
  if (cells_per_step_ < 1) {
    throw Error("lattice_spacing " + std::to_string(controls.options().lattice_spacing) +
                " m is not a whole number of map cells at resolution " + std::to_string(resolution) + " m");
  }
  const double spacing = controls.options().lattice_spacing;
  const int n = adaptations_.size();
  for (int k = 0; k < kNumHeadings; ++k) {
    start_footprint_[static_cast<std::size_t>(k)] =
        footprintCells(robot.footprint, {0.0, 0.0, HeadingSet::angle(k)}, resolution);
    auto& list = by_heading_[static_cast<std::size_t>(k)];
    const auto& prims = controls.forHeading(k);
    list.resize(prims.size() * static_cast<std::size_t>(n * n));
    for (std::size_t p = 0; p < prims.size(); ++p) {
      const Primitive& prim = prims[p];
      for (int a = 0; a < n; ++a) {
        const CellIndex oa = adaptations_.offset(k, a);
        const Pose2 start{oa.i * resolution, oa.j * resolution, HeadingSet::angle(k)};
        for (int b = 0; b < n; ++b) {
          const CellIndex ob = adaptations_.offset(prim.end_heading, b);
          const Pose2 end{prim.dx * spacing + ob.i * resolution, prim.dy * spacing + ob.j * resolution,
                          HeadingSet::angle(prim.end_heading)};
          AdaptedEdge& e = list[(p * static_cast<std::size_t>(n) + static_cast<std::size_t>(a)) *
                                    static_cast<std::size_t>(n) +
                                static_cast<std::size_t>(b)];
          double len = 0.0;
          std::vector<Primitive::Sample> poses;
          if (prim.direction == Direction::kTurnInPlace) {
            // A turn in place stays where it is: only between adaptations at the same position.
            if (oa.i != ob.i || oa.j != ob.j) continue;
            poses = prim.sample(sampleCount(prim, robot, resolution), spacing);
            for (auto& q : poses) {
              q.pose.x += start.x;
              q.pose.y += start.y;
            }
          } else if (a == adaptations_.zero() && b == adaptations_.zero()) {
            poses = prim.sample(sampleCount(prim, robot, resolution), spacing);
            len = prim.length;
          } else {
            poses = connect(start, end, robot.maxCurvature(), resolution, &len,
                            prim.direction == Direction::kReverse);
          }
          if (poses.empty()) continue;
          e.motion = makeMotion(std::move(poses), len, robot, resolution, prim.direction);
          e.motion.end_heading = prim.end_heading;
          e.motion.dx = prim.dx;
          e.motion.dy = prim.dy;
          e.motion.end_di = prim.dx * cells_per_step_ + ob.i;
          e.motion.end_dj = prim.dy * cells_per_step_ + ob.j;
          e.min_cost = minCost(
              e.motion, static_cast<float>(prim.direction == Direction::kReverse ? robot.reverse.max_speed
                                                                                 : robot.max_speed));
          e.feasible = true;
        }
      }
    }
  }
  for (int k = 0; k < kNumHeadings; ++k) {
    const auto& list = by_heading_[static_cast<std::size_t>(k)];
    auto& heads = heads_[static_cast<std::size_t>(k)];
    auto& offsets = head_offsets_[static_cast<std::size_t>(k)];
    offsets.push_back(0);
    for (std::size_t slot = 0; slot * static_cast<std::size_t>(n) < list.size(); ++slot) {
      for (int b = 0; b < n; ++b) {
        const AdaptedEdge& e = list[slot * static_cast<std::size_t>(n) + static_cast<std::size_t>(b)];
        if (e.feasible) heads.push_back({e.min_cost, e.motion.free_cost, b});
      }
      offsets.push_back(heads.size());
    }
  }
}

std::size_t EdgeLibrary::edgeCount() const {
  std::size_t n = 0;
  for (const auto& v : by_heading_) n += v.size();
  return n;
}

std::size_t EdgeLibrary::feasibleCount() const {
  std::size_t n = 0;
  for (const auto& v : by_heading_) {
    for (const auto& e : v) n += e.feasible ? 1 : 0;
  }
  return n;
}

std::size_t EdgeLibrary::swathCellCount() const {
  std::size_t n = 0;
  for (const auto& v : by_heading_) {
    for (const auto& e : v) n += e.motion.swath.size();
  }
  return n;
}

Timing timeMotion(const Motion& m, const std::uint8_t* cells, std::ptrdiff_t width,
                  const LatticeMapData& data, float v_in, float accel, float decel, std::vector<float>& v,
                  std::vector<float>& ds) {
  const std::size_t n = m.samples.size();
  const std::size_t steps = (n + 1) / 2;
  v.resize(steps + 1);
  ds.resize(steps);
  v[0] = v_in;
  bool braked = false;  // a cap below the speed reached: the backward pass has work to do
  float t = 0.0F;
  for (std::size_t k = 0; k < steps; ++k) {
    const auto& a = m.samples[2 * k];
    float cap = std::min(a.curvature_cap, data.terrainSpeed(cells[a.di + a.dj * width]));
    float step = a.ds;
    if (2 * k + 1 < n) {
      const auto& b = m.samples[2 * k + 1];
      cap = std::min(cap, std::min(b.curvature_cap, data.terrainSpeed(cells[b.di + b.dj * width])));
      step += b.ds;
    }
    ds[k] = step;
    if (v[k] >= cap) {  // cruising at or above the cap: no square root needed
      braked = braked || v[k] > cap;
      v[k + 1] = cap;
    } else {
      v[k + 1] = std::min(cap, std::sqrt(v[k] * v[k] + 2.0F * accel * step));
    }
    t += 2.0F * step / (v[k] + v[k + 1]);
  }
  if (braked) {
    for (std::size_t k = steps; k-- > 0;)
      v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0F * decel * ds[k]));
    t = 0.0F;
    for (std::size_t k = 0; k < steps; ++k) t += 2.0F * ds[k] / (v[k] + v[k + 1]);
  }
  // A zero cap (lethal terrain) makes a sum of speeds zero and t infinite.
  if (!std::isfinite(t)) return {std::numeric_limits<double>::infinity(), 0.0F};
  return {static_cast<double>(t), v[steps]};
}

}  // namespace tseasl::keasl

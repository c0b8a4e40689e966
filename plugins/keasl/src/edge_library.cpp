#include "edge_library.hpp"

#include "tseasl/core/error.hpp"
#include "tseasl/core/spiral.hpp"

#include <cmath>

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

std::vector<Primitive::Sample> connect(const Pose2& start, const Pose2& end, double max_curvature,
                                       double resolution, double* length) {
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
          auto poses =
              a == adaptations_.zero() && b == adaptations_.zero()
                  ? prim.sample(std::max(1, static_cast<int>(std::ceil(prim.length / (resolution * 0.5)))),
                                spacing)
                  : connect(start, end, robot.maxCurvature(), resolution, &len);
          if (a == adaptations_.zero() && b == adaptations_.zero()) len = prim.length;
          if (poses.empty()) continue;
          e.motion = makeMotion(std::move(poses), len, robot, resolution);
          e.motion.end_heading = prim.end_heading;
          e.motion.dx = prim.dx;
          e.motion.dy = prim.dy;
          e.motion.end_di = prim.dx * cells_per_step_ + ob.i;
          e.motion.end_dj = prim.dy * cells_per_step_ + ob.j;
          float cost = 0.0F;
          for (const auto& s : e.motion.samples) cost += s.ds * s.inv_curvature_cap;
          e.static_cost = cost;
          e.feasible = true;
        }
      }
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

}  // namespace tseasl::keasl

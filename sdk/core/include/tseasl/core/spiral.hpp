#pragma once
// Cubic curvature spirals (Nagy and Kelly; the Howard lab's trajectory generator): kappa(s) is a
// cubic polynomial through the knots kappa(0) = k0, kappa(sf/3) = p1, kappa(2 sf/3) = p2,
// kappa(sf) = kf. solveSpiral finds p1, p2, sf by Newton's method so that the curve from the
// origin at heading 0 ends exactly at (x, y, yaw).

#include "tseasl/core/types.hpp"

#include <array>
#include <optional>
#include <vector>

namespace tseasl {

struct CubicSpiral {
  double k0 = 0.0, p1 = 0.0, p2 = 0.0, kf = 0.0, sf = 0.0;

  [[nodiscard]] double curvature(double s) const;
  [[nodiscard]] double heading(double s) const;
  /// The pose at arc length s from the origin at heading 0 (Simpson integration).
  [[nodiscard]] Pose2 pose(double s, int steps = 64) const;
  /// Poses every ds (the last exactly at sf), with curvature.
  struct Sample {
    Pose2 pose;
    double kappa;
    double s;
  };
  [[nodiscard]] std::vector<Sample> sample(int count) const;
};

/// How far the end of `sp` (CubicSpiral::pose at sf, 64 intervals) is from (x, y, yaw): x, y
/// and the heading's difference, and their derivatives in (p1, p2, sf), row by row, exact for
/// that integration (one pass over its nodes): what solveSpiral's Newton steps are made of.
struct SpiralResidual {
  std::array<double, 3> r;
  std::array<std::array<double, 3>, 3> jacobian;
};
[[nodiscard]] SpiralResidual spiralResidual(const CubicSpiral& sp, double x, double y, double yaw);

/// Solves the boundary value problem from (0, 0, 0, k0) to (x, y, yaw, kf). std::nullopt when
/// Newton's method does not converge to within 1e-7 m and 1e-7 rad.
[[nodiscard]] std::optional<CubicSpiral> solveSpiral(double x, double y, double yaw, double k0 = 0.0,
                                                     double kf = 0.0);

}  // namespace tseasl

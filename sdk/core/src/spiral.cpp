#include "tseasl/core/spiral.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace tseasl {

namespace {
struct Coefficients {
  double a, b, c, d;
};
Coefficients coefficients(const CubicSpiral& sp) {
  const double s = sp.sf;
  return {sp.k0, -(11.0 * sp.k0 - 18.0 * sp.p1 + 9.0 * sp.p2 - 2.0 * sp.kf) / (2.0 * s),
          9.0 * (2.0 * sp.k0 - 5.0 * sp.p1 + 4.0 * sp.p2 - sp.kf) / (2.0 * s * s),
          -9.0 * (sp.k0 - 3.0 * sp.p1 + 3.0 * sp.p2 - sp.kf) / (2.0 * s * s * s)};
}
/// theta(s) = s (a + s (b / 2 + s (c / 3 + s d / 4))), its divisions done once: the integrations
/// evaluate it many times on one spiral.
struct HeadingPolynomial {
  double a, b2, c3, d4;
  explicit HeadingPolynomial(const Coefficients& k) : a(k.a), b2(k.b / 2.0), c3(k.c / 3.0), d4(k.d / 4.0) {}
  [[nodiscard]] double operator()(double s) const { return s * (a + s * (b2 + s * (c3 + s * d4))); }
};
}  // namespace

double CubicSpiral::curvature(double s) const {
  const auto [a, b, c, d] = coefficients(*this);
  return a + s * (b + s * (c + s * d));
}

double CubicSpiral::heading(double s) const {
  return HeadingPolynomial(coefficients(*this))(s);
}

Pose2 CubicSpiral::pose(double s, int steps) const {
  // Composite Simpson's rule over [0, s] for x = int cos(theta), y = int sin(theta).
  const int n = steps + (steps % 2);
  const double h = s / n;
  const HeadingPolynomial theta(coefficients(*this));
  double x = 0.0;
  double y = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double w = (k == 0 || k == n) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    const double th = theta(k * h);
    x += w * std::cos(th);
    y += w * std::sin(th);
  }
  return {x * h / 3.0, y * h / 3.0, heading(s)};
}

std::vector<CubicSpiral::Sample> CubicSpiral::sample(int count) const {
  // Cumulative: Simpson's rule over each interval (8 sub-steps), added to the previous sample.
  std::vector<Sample> out;
  out.reserve(static_cast<std::size_t>(count) + 1);
  double x = 0.0;
  double y = 0.0;
  out.push_back({{0.0, 0.0, heading(0.0)}, curvature(0.0), 0.0});
  constexpr int kSub = 8;
  const HeadingPolynomial theta(coefficients(*this));
  for (int k = 1; k <= count; ++k) {
    const double s0 = sf * (k - 1) / count;
    const double s1 = sf * k / count;
    const double h = (s1 - s0) / kSub;
    double sx = 0.0;
    double sy = 0.0;
    for (int q = 0; q <= kSub; ++q) {
      const double w = (q == 0 || q == kSub) ? 1.0 : (q % 2 == 1 ? 4.0 : 2.0);
      const double th = theta(s0 + q * h);
      sx += w * std::cos(th);
      sy += w * std::sin(th);
    }
    x += sx * h / 3.0;
    y += sy * h / 3.0;
    out.push_back({{x, y, heading(s1)}, curvature(s1), s1});
  }
  return out;
}

std::optional<CubicSpiral> solveSpiral(double x, double y, double yaw, double k0, double kf) {
  const double dist = std::hypot(x, y);
  if (dist < 1e-9) return std::nullopt;
  const double dth = normalizeAngle(yaw);
  CubicSpiral sp;
  sp.k0 = k0;
  sp.kf = kf;
  sp.sf = dist * (dth * dth / 5.0 + 1.0) + 2.0 * std::abs(dth) / 5.0;
  sp.p1 = sp.p2 = dth / sp.sf;
  auto residual = [&](const CubicSpiral& c) {
    const Pose2 p = c.pose(c.sf);
    return Eigen::Vector3d(p.x - x, p.y - y, normalizeAngle(p.yaw - dth));
  };
  Eigen::Vector3d r = residual(sp);
  for (int iter = 0; iter < 60; ++iter) {
    if (std::abs(r.x()) < 1e-7 && std::abs(r.y()) < 1e-7 && std::abs(r.z()) < 1e-7) {
      return sp.sf > 0.0 ? std::optional<CubicSpiral>(sp) : std::nullopt;
    }
    Eigen::Matrix3d jac;
    constexpr double kH = 1e-6;
    for (int col = 0; col < 3; ++col) {
      CubicSpiral q = sp;
      double* param = col == 0 ? &q.p1 : (col == 1 ? &q.p2 : &q.sf);
      *param += kH;
      jac.col(col) = (residual(q) - r) / kH;
    }
    const Eigen::Vector3d step = jac.fullPivLu().solve(-r);
    if (!step.allFinite()) return std::nullopt;
    // Damped step: halve until the residual shrinks.
    double scale = 1.0;
    bool improved = false;
    for (int tries = 0; tries < 12; ++tries) {
      CubicSpiral q = sp;
      q.p1 += scale * step.x();
      q.p2 += scale * step.y();
      q.sf += scale * step.z();
      if (q.sf > 1e-6) {
        const Eigen::Vector3d rq = residual(q);
        if (rq.norm() < r.norm()) {
          sp = q;
          r = rq;
          improved = true;
          break;
        }
      }
      scale *= 0.5;
    }
    if (!improved) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace tseasl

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

/// One Simpson pass over the same 64 intervals as CubicSpiral::pose, so the residual is pose's to
/// the bit. In u = s / sf the heading is theta = sf P(u) with P linear in p1 and p2 and free of sf
/// (the coefficients' b sf, c sf^2, d sf^3 do not depend on sf), so each derivative of x = sf int
/// cos(theta) du and y = sf int sin(theta) du is another integral over the same nodes:
/// differentiating the discrete sum itself, the Jacobian is exact for the residual Newton drives
/// to zero.
SpiralResidual spiralResidual(const CubicSpiral& sp, double x, double y, double yaw) {
  constexpr int kIntervals = 64;  // CubicSpiral::pose's default
  const double sf = sp.sf;
  const HeadingPolynomial theta(coefficients(sp));
  // dP/dp1 and dP/dp2, from the coefficients' dependence on the knots (per unit of p1, b sf, c sf^2
  // and d sf^3 change by 9, -45/2 and 27/2; per unit of p2 by -9/2, 18 and -27/2).
  const auto P1 = [](double u) { return u * u * (9.0 / 2.0 + u * (-45.0 / 6.0 + u * 27.0 / 8.0)); };
  const auto P2 = [](double u) { return u * u * (-9.0 / 4.0 + u * (6.0 + u * -27.0 / 8.0)); };
  const double step = sf / kIntervals;
  double cx = 0.0, sy = 0.0;  // sums of cos and sin (Simpson-weighted)
  double sx1 = 0.0, cy1 = 0.0, sx2 = 0.0, cy2 = 0.0, sxt = 0.0, cyt = 0.0;
  for (int k = 0; k <= kIntervals; ++k) {
    const double w = (k == 0 || k == kIntervals) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    const double u = static_cast<double>(k) / kIntervals;
    const double th = theta(k * step);
    const double c = std::cos(th);
    const double sn = std::sin(th);
    cx += w * c;
    sy += w * sn;
    const double q1 = P1(u);
    const double q2 = P2(u);
    sx1 += w * sn * q1;
    cy1 += w * c * q1;
    sx2 += w * sn * q2;
    cy2 += w * c * q2;
    sxt += w * sn * th;
    cyt += w * c * th;
  }
  const double end_x = cx * step / 3.0;
  const double end_y = sy * step / 3.0;
  const double end_yaw = theta(sf);
  SpiralResidual out;
  out.r = {end_x - x, end_y - y, normalizeAngle(end_yaw - yaw)};
  // d(sf int cos(theta) du) / dp = -sf^2 int sin(theta) dP/dp du; / dsf = int cos(theta) du -
  // int sin(theta) theta du (theta = sf P); the same for y with cos and sin swapped and a plus.
  const double h = 1.0 / (3.0 * kIntervals);
  const double sf2 = sf * sf;
  const double jac[3][3] = {{-sf2 * sx1 * h, -sf2 * sx2 * h, end_x / sf - sxt * h},
                            {sf2 * cy1 * h, sf2 * cy2 * h, end_y / sf + cyt * h},
                            {sf * P1(1.0), sf * P2(1.0), end_yaw / sf}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      out.jacobian[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = jac[i][j];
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
  SpiralResidual now = spiralResidual(sp, x, y, dth);
  for (int iter = 0; iter < 60; ++iter) {
    const Eigen::Vector3d r(now.r[0], now.r[1], now.r[2]);
    if (std::abs(r.x()) < 1e-7 && std::abs(r.y()) < 1e-7 && std::abs(r.z()) < 1e-7) {
      return sp.sf > 0.0 ? std::optional<CubicSpiral>(sp) : std::nullopt;
    }
    Eigen::Matrix3d jac;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        jac(i, j) = now.jacobian[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    }
    const Eigen::Vector3d step = jac.fullPivLu().solve(-r);
    if (!step.allFinite()) return std::nullopt;
    // Damped step: halve until the residual shrinks (the trial's Jacobian is the next step's).
    double scale = 1.0;
    bool improved = false;
    for (int tries = 0; tries < 12; ++tries) {
      CubicSpiral q = sp;
      q.p1 += scale * step.x();
      q.p2 += scale * step.y();
      q.sf += scale * step.z();
      if (q.sf > 1e-6) {
        const SpiralResidual trial = spiralResidual(q, x, y, dth);
        if (std::hypot(trial.r[0], trial.r[1], trial.r[2]) < r.norm()) {
          sp = q;
          now = trial;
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

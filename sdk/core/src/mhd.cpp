#include "tseasl/core/mhd.hpp"

#include <algorithm>
#include <limits>

namespace tseasl {

double directedMhd(const Trajectory& a, const Trajectory& b, double sample_step) {
  if (a.empty()) return 0.0;
  if (b.empty()) return std::numeric_limits<double>::infinity();
  const Trajectory samples = a.size() > 1 ? a.resampled(sample_step) : a;
  double sum = 0.0;
  for (const auto& p : samples.points) {
    const double d = distanceToPolyline(b, p.position());
    sum += d < kMhdZeroTolerance ? 0.0 : d;
  }
  return sum / static_cast<double>(samples.size());
}

double symmetricMhd(const Trajectory& a, const Trajectory& b, double sample_step) {
  return std::max(directedMhd(a, b, sample_step), directedMhd(b, a, sample_step));
}

}  // namespace tseasl

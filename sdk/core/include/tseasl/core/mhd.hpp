#pragma once
// Plan stability metric: the modified Hausdorff distance between successive trajectories
// (Dubuisson and Jain 1994), as the TSEASL paper uses it.

#include "tseasl/core/trajectory.hpp"

namespace tseasl {

/// Distances below this many metres count as zero, so that a trajectory that is a piece of the
/// other scores exactly 0 despite floating-point rounding in the projection.
inline constexpr double kMhdZeroTolerance = 1e-9;

/// Directed mean distance h(A, B) = 1/|A| sum_a min_b d(a, b): A is sampled every `sample_step`
/// metres along its polyline (endpoints included), B is measured as a polyline. 0 when A is
/// empty; +infinity when only B is empty.
[[nodiscard]] double directedMhd(const Trajectory& a, const Trajectory& b, double sample_step = 0.1);

/// Dubuisson and Jain's symmetric MHD: max(h(A, B), h(B, A)).
[[nodiscard]] double symmetricMhd(const Trajectory& a, const Trajectory& b, double sample_step = 0.1);

}  // namespace tseasl

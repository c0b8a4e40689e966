#pragma once
// Repair of a previous trajectory that now collides (the TSEASL paper's "t_prev' optimizer",
// ALGORITHMS.md section 7): ARA* on a lattice aligned with the reference trajectory. Stations
// every `station_spacing` metres along it (and its end), lateral offsets d in [-range, range] in
// steps of `lateral_step` at each station; an edge joins station k to k + 1 or k + 2 with a
// quintic lateral transition (zero slope and curvature at both ends) mapped onto the reference;
// edges over the curvature limit or in collision are rejected. Cost = duration at the speed caps
// plus `deviation_weight` seconds per metre of lateral offset per metre travelled, so that the
// parts away from the collision stay where they were. Start and end are on the reference; only
// the window from `approach_distance` before the first collision to `rejoin_distance` past the
// last one is searched, the rest of the reference is kept as it is. When the lattice finds no way
// round, rejoinFromDetour joins a given detour (the new plan) back to the reference.

#include "tseasl/core/ara_star.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/trajectory.hpp"

namespace tseasl {

struct RepairOptions {
  double station_spacing = 2.0;   ///< m between stations
  double lateral_range = 3.0;     ///< m, largest offset either side
  double lateral_step = 0.25;     ///< m between offsets
  double max_lateral_rate = 0.6;  ///< largest |change of offset| per metre along the reference
  /// s per (m offset x m travelled). 0.1 keeps a repair around a 0.6 m tree within about 7-9 m of
  /// it at 0.15 % more duration than 0 (which bends the whole reference for a marginal gain).
  double deviation_weight = 0.1;
  /// m past the reference's last colliding sample at which the repair must be back on it; the
  /// rest of the reference is kept as it is and not searched (a collision-free reference is
  /// searched whole).
  double rejoin_distance = 10.0;
  /// m before the reference's first colliding sample from which the repair may leave it; what
  /// comes before is kept as it is and not searched. 12 m give room for a 3 m shift.
  double approach_distance = 12.0;
  /// m of the reference past its last colliding sample within which a detour (rejoinFromDetour)
  /// may join it again; 0 = a detour is never joined back.
  double detour_rejoin_distance = 30.0;
  SearchOptions search{2.0, 0.5, 1.0, true};
  /// Empty string when usable, otherwise what is wrong (names the field).
  [[nodiscard]] std::string validate() const;
};

struct RepairOutcome {
  bool found = false;
  Trajectory path;      ///< geometry (x, y, yaw, kappa, s, direction); not timed
  SearchResult search;  ///< ARA*'s statistics
  /// When not found for another reason than the search's: what the repair cannot do (empty
  /// otherwise).
  std::string cannot;
};

/// Repairs `reference` on the checker's map. The result starts at the reference's first point
/// and ends at its last. A reference that changes direction (cusps, turns in place) is repaired
/// only within the one motion segment that collides, forwards or in reverse, the rest kept point
/// for point; when the collision lies in a turn in place or in more than one segment it is not
/// repaired (`cannot` says why).
[[nodiscard]] RepairOutcome repairAlongReference(const Trajectory& reference, const CollisionChecker& checker,
                                                 const RepairOptions& options, const StopCondition& stop);

/// For when the lateral lattice finds no repair (the way round needs more than its range, or
/// bends sharper than its transitions): `detour`, a collision-free trajectory from the same start
/// (the new plan t_now), followed up to a point P, then a quintic connector (position, heading
/// and curvature matched at both ends) to a point Q of the reference past its last collision,
/// then the reference from Q on, point for point. Of the connectors within the curvature limit,
/// the first free one in the order of duration plus `deviation_weight` times the detour's offset
/// from the reference (as the lattice's cost) is taken: the reference is rejoined as soon as it
/// costs little, so only the part that needs it changes. Checks the stop condition's deadline
/// and cancel flag, not its expansion cap. Not found when the reference does not collide. With
/// cusps: the reference's one colliding drive segment is joined from a segment of the detour that
/// drives the same way (the detour kept up to there, the reference after that segment).
[[nodiscard]] RepairOutcome rejoinFromDetour(const Trajectory& reference, const Trajectory& detour,
                                             const CollisionChecker& checker, const RepairOptions& options,
                                             const StopCondition& stop);

}  // namespace tseasl

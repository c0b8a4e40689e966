#pragma once
// KEASL's edge library: for every start heading, primitive, start adaptation and end adaptation,
// the adapted edge (re-solved spiral between the adapted poses, curvature-checked, with samples
// and swath), built once per map resolution and shared read-only by all sessions.

#include "tseasl/core/lattice.hpp"
#include "tseasl/core/lattice_search.hpp"
#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/terrain.hpp"

#include <array>
#include <vector>

namespace tseasl::keasl {

/// The discrete adaptation set: offsets in whole map cells, lateral and longitudinal in the
/// node's heading frame (rounded to the heading's nearest grid directions), so swaths stay valid.
class AdaptationSet {
 public:
  AdaptationSet() = default;
  AdaptationSet(const std::vector<int>& lateral_cells, const std::vector<int>& longitudinal_cells);
  [[nodiscard]] int size() const { return static_cast<int>(lateral_.size()); }
  /// Cell offset of adaptation a at heading k.
  [[nodiscard]] CellIndex offset(int heading, int a) const {
    return offsets_[static_cast<std::size_t>(heading)][static_cast<std::size_t>(a)];
  }
  /// The index of the zero offset.
  [[nodiscard]] int zero() const { return zero_; }

 private:
  std::vector<int> lateral_;
  std::vector<int> longitudinal_;
  std::array<std::vector<CellIndex>, kNumHeadings> offsets_;
  int zero_ = 0;
};

/// The wheel contact points of one pose as bilinear stencils on the elevation layer: for each
/// contact (front-left, front-right, rear-left, rear-right) the cell whose centre is below and
/// left of it, relative to the motion's start cell, and the contact's fractional position from
/// that centre towards the next ones. Precomputed per pose in the library, so the search reads
/// 16 elevations and does no trigonometry.
/// Four floats in one SIMD register (GCC and Clang vector extensions, any target): the search's
/// attitude reads a contact's bilinear patch with one load and weighs it with one multiply.
using Float4 = float __attribute__((vector_size(16)));

struct ContactStencil {
  std::array<std::int16_t, 4> di;
  std::array<std::int16_t, 4> dj;
  std::array<float, 4> fu;
  std::array<float, 4> fv;
};

/// The stencils of a motion's poses 1..n, and the cells they read (inclusive bounds).
struct MotionContacts {
  std::vector<ContactStencil> poses;
  int min_di = 0, max_di = 0, min_dj = 0, max_dj = 0;
};

/// Stencils for poses relative to the start cell's centre (the first pose, the start, is left
/// out: the edge before checked it).
[[nodiscard]] MotionContacts contactStencils(const std::vector<Primitive::Sample>& poses,
                                             const RobotModel& robot, double resolution);

/// The ground under a map for the search: the attitude and the limits it sets at a pose from its
/// stencil. Inactive (every answer "unknown") on a map without elevation or for a 2D search.
class TerrainView {
 public:
  TerrainView(const CostMap& map, const RobotModel& robot, bool active);
  [[nodiscard]] bool active() const { return active_; }
  /// Bytes of its per-cell tables.
  [[nodiscard]] std::size_t bytes() const { return patches_.capacity() * sizeof(Float4) + steep_.capacity(); }

  /// What the ground allows at one pose.
  struct Limits {
    bool feasible;  ///< the use is at most the limit asked for (kUseMargin: within the limits)
    float cap;      ///< speed cap (m/s) from the attitude (a pose beyond the limits: theirs)
    float accel;    ///< acceleration and braking the slope leaves, the way the robot drives
    float decel;
    bool beyond = false;  ///< the use is above 1 + kLeaveSlack: a path leaving them is still leaving
  };
  /// The limits at the pose of `stencil` for a motion from cell (i, j), driven backwards when
  /// `reverse`; a use above `limit` is infeasible. Unknown elevation under a contact: no limit.
  [[nodiscard]] Limits at(const ContactStencil& stencil, int i, int j, bool inside, bool reverse,
                          double limit = kUseMargin) const;
  /// True when every cell the contacts of a motion from (i, j) read is on the map (the fast path).
  [[nodiscard]] bool inside(const MotionContacts& c, int i, int j) const {
    return i + c.min_di >= 0 && j + c.min_dj >= 0 && i + c.max_di < width_ && j + c.max_dj < height_;
  }
  /// Whether every pose of a motion from (i, j) is within the attitude limits (a turn in place).
  [[nodiscard]] bool allFeasible(const MotionContacts& c, int i, int j) const;
  /// True when the ground under every contact of a motion from (i, j) is so gentle that no pose
  /// of it can feel the attitude or the slope (use at most speed_knee, acceleration and braking
  /// unchanged): the motion is timed as on flat ground, with exactly the same result. Decided on
  /// tiles of kTile x kTile cells holding their steepest cell-to-cell rise.
  [[nodiscard]] bool gentle(const MotionContacts& c, int i, int j) const;
  static constexpr int kTile = 8;

  /// The search refuses poses using more than this of the limits, so that the evaluation of the
  /// path it finds (in double precision, pose by pose) never finds one beyond them.
  static constexpr double kUseMargin = 1.0 - 1e-3;
  /// The same margin for an edge from beyond the limits (AttitudeExit): it is still leaving while
  /// its poses are beyond 1 + kLeaveSlack and held to the exit's allowance less kLeaveSlack, so
  /// that the evaluation, which leaves at 1 and allows the allowance, agrees.
  static constexpr double kLeaveSlack = 1e-3;

 private:
  bool active_;
  const float* z_ = nullptr;
  /// Per cell, the bilinear patch up to its right and upper neighbours' centres, elevations taken
  /// from z_ref_: z00, z10 - z00, z01 - z00, z11 - z10 - z01 + z00 (NaN in the first where one of
  /// the four is unknown or off the map). In float: relative to z_ref_ the rounding (below 1e-5 m
  /// for ground within a few hundred metres of it) stays far inside kUseMargin.
  std::vector<Float4> patches_;
  double z_ref_ = 0.0;
  /// Travel grades up to which the slope leaves the acceleration as on the flat, and down to whose
  /// negative the braking (a hair inside the true thresholds: skipping the formula within them
  /// changes nothing).
  double accel_free_grade_ = 0.0;
  double decel_free_grade_ = 0.0;
  double knee2_ = 0.0;  ///< speed_knee squared: uses compared squared, most without a square root
  double inv_sin_max_roll2_ = 0.0;
  double inv_tan_max_pitch2_ = 0.0;
  int width_ = 0;
  int height_ = 0;
  double inv_wheelbase2_ = 0.0;  ///< 1 / (2 wheelbase)
  double inv_track2_ = 0.0;
  AttitudeLimits limits_;
  RobotModel robot_;  ///< its limits, through the core's formulas (terrain.hpp)
  int tiles_w_ = 0;
  int tiles_h_ = 0;
  std::vector<std::uint8_t> steep_;  ///< per tile: a rise steep enough to matter somewhere in it
};

struct AdaptedEdge {
  bool feasible = false;
  /// A lower bound of the edge's cost from any entry speed up to the speed limit of its direction
  /// (max_speed, reverse.max_speed backwards) on any terrain (the search's pairwise timing, each
  /// pair entered at that limit at most, times the reverse cost factor; a turn in place's
  /// duration): an edge to a successor whose g is already below g + min_cost need not be checked
  /// or timed.
  float min_cost = 0.0F;
  /// Per timing step k (pairs of samples, as timeMotion takes them), a lower bound of the time
  /// of steps k .. end on any terrain from any entry speed (restTimeBounds): with the time of the
  /// steps before, a running lower bound of the edge's duration.
  std::vector<float> rest_time;
  Motion motion;  ///< relative to the start lattice point's cell (not the adapted pose)
  MotionContacts contacts;
};

/// What the search reads of an edge before it decides to check and time it, kept apart from the
/// edges themselves so that the hot loop touches a few bytes per candidate.
struct EdgeHead {
  float min_cost;
  float free_cost;  ///< the motion's free-ground cost
  int b;            ///< the end adaptation
};

class EdgeLibrary {
 public:
  EdgeLibrary(const ControlSet& controls, const AdaptationSet& adaptations, const RobotModel& robot,
              double resolution);

  [[nodiscard]] const AdaptedEdge& edge(int heading, std::size_t primitive, int a, int b) const {
    const auto n = static_cast<std::size_t>(adaptations_.size());
    return by_heading_[static_cast<std::size_t>(heading)]
                      [(primitive * n + static_cast<std::size_t>(a)) * n + static_cast<std::size_t>(b)];
  }
  /// The feasible edges of (heading, primitive, start adaptation), in order of end adaptation.
  [[nodiscard]] std::pair<const EdgeHead*, const EdgeHead*> heads(int heading, std::size_t primitive,
                                                                  int a) const {
    const auto& offsets = head_offsets_[static_cast<std::size_t>(heading)];
    const std::size_t slot =
        primitive * static_cast<std::size_t>(adaptations_.size()) + static_cast<std::size_t>(a);
    const EdgeHead* base = heads_[static_cast<std::size_t>(heading)].data();
    return {base + offsets[slot], base + offsets[slot + 1]};
  }
  [[nodiscard]] const ControlSet& controls() const { return controls_; }
  [[nodiscard]] const AdaptationSet& adaptations() const { return adaptations_; }
  [[nodiscard]] int cellsPerLatticeStep() const { return cells_per_step_; }
  [[nodiscard]] double resolution() const { return resolution_; }
  [[nodiscard]] std::size_t edgeCount() const;
  [[nodiscard]] std::size_t feasibleCount() const;
  /// The most edges one adapted state has (a heading's primitives times the end adaptations):
  /// edge (primitive p, end adaptation b) is its number p * adaptations + b.
  [[nodiscard]] std::size_t edgesPerState() const { return edges_per_state_; }
  /// The farthest (in cells, along either axis) any edge's samples or swath reach from its
  /// source cell.
  [[nodiscard]] int reachCells() const { return reach_cells_; }
  [[nodiscard]] std::size_t swathCellCount() const;
  /// The start footprint cells at heading k (for start-state checks).
  [[nodiscard]] const std::vector<CellIndex>& startFootprint(int k) const {
    return start_footprint_[static_cast<std::size_t>(k)];
  }

 private:
  const ControlSet& controls_;
  AdaptationSet adaptations_;
  double resolution_;
  int cells_per_step_;
  std::array<std::vector<AdaptedEdge>, kNumHeadings> by_heading_;
  std::array<std::vector<EdgeHead>, kNumHeadings> heads_;
  std::array<std::vector<std::size_t>, kNumHeadings> head_offsets_;  ///< per (primitive, a), and one past
  std::array<std::vector<CellIndex>, kNumHeadings> start_footprint_;
  std::size_t edges_per_state_ = 0;
  int reach_cells_ = 0;
};

/// Solves a curvature-limited spiral from `start` to `end` (both relative to one origin) and
/// samples it every <= resolution / 2. Empty when it does not converge, loops (longer than 1.5 x
/// the distance) or exceeds the curvature limit. `reverse`: the robot drives it backwards (the
/// spiral is solved along the way it travels, its body facing the other way).
[[nodiscard]] std::vector<Primitive::Sample> connect(const Pose2& start, const Pose2& end,
                                                     double max_curvature, double resolution, double* length,
                                                     bool reverse = false);

/// An edge's duration and its exit speed.
struct Timing {
  double duration;
  float v_end;
  bool gave_up = false;  ///< stopped at GiveUp::above (duration +inf)
};
/// restTimeBounds of a motion: entry k bounds the time of timing steps k .. end from below, for
/// k >= 1 (a step's speeds are at most the curvature caps of its own and the previous step;
/// terrain only lowers them), shaved against float rounding; the last entry, past the end, is 0.
[[nodiscard]] std::vector<float> restTimeBounds(const Motion& m);
/// When the caller has no use for an edge whose duration is `above` or more (it could not lower
/// its successor's g): timeMotion stops as soon as the time of the steps timed plus `rest`
/// (restTimeBounds) exceeds it. Exact: it stops only edges that would have come out longer.
struct GiveUp {
  const float* rest;
  double above;
};
/// Scratch of timeMotion, per context.
struct TimingScratch {
  std::vector<float> v;
  std::vector<float> ds;
  std::vector<float> decel;
};
/// The ground an edge is timed on: its contact stencils from cell (i, j) in `view`.
struct EdgeGround {
  const TerrainView* view;
  const MotionContacts* contacts;
  int i;
  int j;
  /// For an online edge from a pose beyond the attitude limits: the AttitudeExit allowance of
  /// that pose (0: the edge starts within them). Its leading poses are held to it; the edge must
  /// end within the limits.
  double leaving_allowance = 0.0;
};
/// Duration of a motion from speed v_in (>= 0, along the way it drives): a forward pass under
/// max_accel and the speed caps (max speed, reverse.max_speed backwards, lateral acceleration,
/// terrain), then a backward pass inside the edge under max_decel so every cap within the edge can
/// be met. The search times edges on pairs of samples (about one
/// map cell) with the lower cap of the two, which halves the work of this hot loop and only ever
/// overestimates; the output trajectory is re-timed exactly at full resolution. +inf for an
/// impassable cap. `cells` points at the map cell the motion's offsets are relative to, `width`
/// is the map's row length. On `ground` (an active TerrainView) every pose also gets the
/// attitude's speed cap and the slope's acceleration and braking (the lower of a pair's), and a
/// pose beyond the attitude limits makes the edge infeasible (+inf). With `give_up`, an edge
/// sure to last at least give_up->above comes back +inf with gave_up set, untimed past that point.
[[nodiscard]] Timing timeMotion(const Motion& m, const std::uint8_t* cells, std::ptrdiff_t width,
                                const LatticeMapData& data, float v_in, float accel, float decel,
                                TimingScratch& scratch, const EdgeGround* ground = nullptr,
                                const GiveUp* give_up = nullptr);

}  // namespace tseasl::keasl

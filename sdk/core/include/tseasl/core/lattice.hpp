#pragma once
// The state lattice: 16 non-uniform headings, a control set generated from the robot model
// (cubic spirals ending exactly on lattice states, curvature-limited, redundant ones pruned,
// rotated and mirrored to every heading), and per map resolution the motion table: samples,
// centre-line cells and swaths of every primitive.

#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/spiral.hpp"
#include "tseasl/core/trajectory.hpp"
#include "tseasl/core/types.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace tseasl {

inline constexpr int kNumHeadings = 16;

/// The 16 headings whose directions are those of the grid vectors (1,0), (2,1), (1,1), (1,2),
/// (0,1), (-1,2), ... so that straight moves end on lattice points.
struct HeadingSet {
  /// The grid vector of heading k (0 <= k < 16).
  static std::array<int, 2> vector(int k);
  /// Heading k's angle (rad) in (-pi, pi].
  static double angle(int k);
  /// The heading closest to yaw.
  static int nearest(double yaw);
  /// The heading index whose angle equals yaw within tol, or -1.
  static int exact(double yaw, double tol = 1e-6);
};

struct ControlSetOptions {
  double lattice_spacing = 1.0;     ///< metres between lattice points
  double max_length = 5.0;          ///< longest primitive (m)
  double min_turning_radius = 2.0;  ///< curvature limit is its inverse (m)
  int max_heading_change = 2;       ///< end heading within +- this many bins of the start
  /// A primitive is dropped when shorter kept ones reproduce its start and end within this
  /// factor of its length (Pivtoraiko and Kelly).
  double pruning_factor = 1.05;
  /// Skid-steer motions, added after the forward set is pruned (so that set is the same with or
  /// without them): the reverse version of every forward primitive up to `reverse_max_length`
  /// metres, and turns in place to the headings up to `turn_max_bins` bins either way.
  bool reverse = false;
  double reverse_max_length = 5.0;  ///< m
  bool turn_in_place = false;
  int turn_max_bins = 8;
  /// Returns "" if usable, otherwise what is wrong (names the field).
  [[nodiscard]] std::string validate() const;
};

/// One motion of the control set, from lattice state (0, 0, start_heading) to
/// (dx, dy, end_heading) in lattice units: forward, in reverse (the forward primitive of the
/// opposite heading driven backwards, the body turned by pi), or a turn in place (dx = dy = 0).
struct Primitive {
  int start_heading = 0;
  int end_heading = 0;
  int dx = 0;
  int dy = 0;
  double length = 0.0;  ///< arc length (m); 0 for a turn in place
  double max_abs_curvature = 0.0;
  Direction direction = Direction::kForward;
  double turn = 0.0;  ///< a turn in place: the signed angle turned (rad)
  // Geometry: the canonical spiral (from heading `canonical_yaw`), then a mirror about y = x
  // (when `mirror`), then `quarter_turns` rotations by 90 degrees.
  CubicSpiral spiral;
  double canonical_yaw = 0.0;
  bool mirror = false;
  int quarter_turns = 0;

  struct Sample {
    Pose2 pose;  ///< relative to the start lattice point
    double kappa;
    double s;
  };
  /// count + 1 samples evenly spaced in arc length (in heading for a turn in place); the last
  /// lands exactly on the end state.
  [[nodiscard]] std::vector<Sample> sample(int count, double lattice_spacing) const;
};

class ControlSet {
 public:
  static ControlSet generate(const ControlSetOptions& options);

  [[nodiscard]] const std::vector<Primitive>& forHeading(int k) const {
    return by_heading_[static_cast<std::size_t>(k)];
  }
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] const ControlSetOptions& options() const { return options_; }

 private:
  /// Appends the reverse primitives and the turns in place the options ask for (after the
  /// forward ones of every heading, in that order).
  void addSkidSteerMotions();

  ControlSetOptions options_;
  std::array<std::vector<Primitive>, kNumHeadings> by_heading_;
};

/// Which motions a search may use: the control set's, narrowed per request (a client that
/// cannot follow reverse motion or turns in place).
struct MotionFilter {
  bool reverse = true;
  bool turn_in_place = true;
  [[nodiscard]] bool allows(Direction d) const {
    return d == Direction::kForward || (d == Direction::kReverse ? reverse : turn_in_place);
  }
};

/// A primitive as a motion on a grid of a given resolution, relative to the start cell.
struct Motion {
  struct Sample {
    std::int16_t di, dj;      ///< cell of the sample relative to the start cell
    float ds;                 ///< arc length this sample stands for (m)
    float inv_curvature_cap;  ///< 1 / curvature_cap
    float curvature_cap;      ///< speed cap from curvature and max speed (m/s)
  };
  int end_heading = 0;
  int dx = 0;  ///< end offset in lattice units
  int dy = 0;
  int end_di = 0;  ///< end offset in cells
  int end_dj = 0;
  double length = 0.0;
  Direction direction = Direction::kForward;
  /// Reverse motions: the cost of their time (reverse.cost_factor); 1 otherwise.
  float cost_factor = 1.0F;
  /// A turn in place: its duration (s), the whole of its cost; 0 otherwise.
  float turn_duration = 0.0F;
  /// turn_duration + cost_factor x the sum of ds / curvature_cap over the samples: the cost on free
  /// ground at the caps, a lower bound of LatticeMapData::motionCost on any map (terrain only
  /// lowers a cap).
  float free_cost = 0.0F;
  std::vector<Sample> samples;                         ///< samples 1..n (the start sample is the start cell)
  std::vector<Primitive::Sample> poses;                ///< samples 0..n, relative to the start cell centre
  std::vector<CellIndex> swath;                        ///< cells swept, minus the start footprint's
  int min_di = 0, max_di = 0, min_dj = 0, max_dj = 0;  ///< bounds of swath and start footprint

  /// The farthest (in cells, along either axis) its bounds, samples or swath reach from its start
  /// cell.
  [[nodiscard]] int reachCells() const {
    int reach = std::max({-min_di, max_di, -min_dj, max_dj});
    for (const auto& s : samples) reach = std::max({reach, std::abs(s.di), std::abs(s.dj)});
    for (const auto& c : swath) reach = std::max({reach, std::abs(c.i), std::abs(c.j)});
    return reach;
  }
};

/// Builds a Motion from poses relative to the start cell's centre (the first pose is the start):
/// centre-line samples, swath (cells swept minus those of the first pose's footprint), bounds,
/// the speed caps of its direction (reverse.max_speed backwards), its cost factor, and for a turn
/// in place its duration (the poses then all at the start's position, at headings close enough
/// for the swath to cover the sweep). The lattice end offset and the end heading are left for the
/// caller.
[[nodiscard]] Motion makeMotion(std::vector<Primitive::Sample> poses, double length, const RobotModel& robot,
                                double resolution, Direction direction = Direction::kForward);

/// How far (in cells) the footprint's farthest point moves between two samples of a turn in place.
inline constexpr double kTurnSampleShift = 0.25;

/// How many samples a primitive gets at a map resolution: one every half cell along its length;
/// for a turn in place, headings close enough that the footprint's farthest point moves at most
/// kTurnSampleShift cells between them (its swath grows the footprint by half that, so it covers
/// the sweep between samples).
[[nodiscard]] int sampleCount(const Primitive& primitive, const RobotModel& robot, double resolution);

class MotionTable {
 public:
  /// Builds the motions of every primitive on a grid of `resolution`. The lattice spacing must be
  /// a whole number of cells (Error otherwise).
  MotionTable(const ControlSet& controls, const RobotModel& robot, double resolution);

  [[nodiscard]] const std::vector<Motion>& forHeading(int k) const {
    return by_heading_[static_cast<std::size_t>(k)];
  }
  [[nodiscard]] const std::vector<CellIndex>& startFootprint(int k) const {
    return start_footprint_[static_cast<std::size_t>(k)];
  }
  [[nodiscard]] int cellsPerLatticeStep() const { return cells_per_step_; }
  [[nodiscard]] double resolution() const { return resolution_; }
  [[nodiscard]] std::size_t swathCellCount() const;

 private:
  double resolution_;
  int cells_per_step_;
  std::array<std::vector<Motion>, kNumHeadings> by_heading_;
  std::array<std::vector<CellIndex>, kNumHeadings> start_footprint_;
};

/// The number of cells per lattice step, or -1 when spacing is not a whole number of cells.
[[nodiscard]] int cellsPerLatticeStep(double lattice_spacing, double resolution);
/// The most cells per lattice step a table is built for: a table's swaths grow with the square
/// of it (at 0.2 m and 1 m spacing, 5 cells, KEASL's library is about 3 MB and 170 ms; at 32 about
/// 40 x that), and a client chooses its map's resolution.
inline constexpr int kMaxCellsPerLatticeStep = 32;
/// Why tables cannot be built for `resolution` ("" when they can): the spacing is not a whole
/// number of its cells, or more than kMaxCellsPerLatticeStep of them.
[[nodiscard]] std::string latticeStepProblem(double lattice_spacing, double resolution);

}  // namespace tseasl

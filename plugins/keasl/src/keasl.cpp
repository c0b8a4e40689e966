// KEASL: the kinodynamic efficiently adaptive state lattice. Nodes are lattice states (x, y,
// heading) that adapt among a discrete set of whole-cell offsets, joined by edges from a library
// precomputed for every (heading, primitive, start adaptation, end adaptation); nodes carry their
// arrival speed and edges last as long as a forward pass under the acceleration limit and the
// speed caps takes. Cost = duration in seconds. See README.md for the design and its choices.

#include "edge_library.hpp"
#include "tseasl/core/lattice_search.hpp"
#include "tseasl/plugin/export.hpp"
#include "tseasl/plugin/lattice_parameters.hpp"
#include "tseasl/plugin/lattice_support.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace tseasl::keasl {
namespace {

using namespace tseasl::plugin;

struct KeaslSettings {
  LatticeSettings lattice;
  bool world_anchor = true;
  /// Plan with the ground's shape on maps with elevation (attitude limits and speeds).
  bool terrain_aware = true;
  std::vector<int> lateral_cells;
  std::vector<int> longitudinal_cells;
};

/// Read-only state shared by every context of one configured KEASL.
struct SharedKeasl {
  RobotModel robot;
  KeaslSettings settings;
  ControlSet controls;
  AdaptationSet adaptations;
  PerResolution<EdgeLibrary> libraries{[this](double resolution) {
    return std::make_shared<const EdgeLibrary>(controls, adaptations, robot, resolution);
  }};
};

/// Per-search scratch of the KEASL graph: the arrival speed of each state (set by the best
/// parent ARA* accepted), valid where its stamp == the search id. In zero pages (ZeroPagedArray),
/// so a plan pays for the states it touches, not for the map's.
struct NodeScratch {
  struct Arrival {
    float speed;
    /// The length (m) of the edge it arrived by: a change of direction there needs the room to
    /// stop from `speed` within it.
    float room;
    std::uint32_t stamp;
  };
  ZeroPagedArray<Arrival> arrival;
  std::uint32_t search = 0;
  // Per lattice state: the lowest g at which one of its states was expanded in the current
  // ARA* iteration (valid where its stamp == iteration).
  struct Expansion {
    double g;
    std::uint32_t stamp;
  };
  ZeroPagedArray<Expansion> expanded;
  std::uint32_t iteration = 0;

  void prepare(std::size_t n, std::size_t lattice_states) {
    if (arrival.size() != n || expanded.size() != lattice_states) {
      arrival.resize(n);
      expanded.resize(lattice_states);
      search = 0;
      iteration = 0;
    } else if (search == 0xffffffffU || iteration > 0xfffffff0U ||
               arrival.residentBytes() + expanded.residentBytes() > AraStar::kKeptRecordBytes) {
      arrival.clear();
      expanded.clear();
      search = 0;
      iteration = 0;
    }
    ++search;
  }
  void set(std::uint32_t s, float v, float edge_length = 1e30F) { arrival[s] = {v, edge_length, search}; }
  [[nodiscard]] float get(std::uint32_t s) const {
    return arrival[s].stamp == search ? arrival[s].speed : 0.0F;
  }
  [[nodiscard]] float roomToStop(std::uint32_t s) const {
    return arrival[s].stamp == search ? arrival[s].room : 1e30F;
  }
  [[nodiscard]] std::size_t bytes() const { return arrival.residentBytes() + expanded.residentBytes(); }
};

/// Time lost stopping from `speed` at the end of the edge before a change of direction instead of
/// going on at it: braking from v to rest takes v / d seconds over v^2 / (2 d) metres that would
/// take v / (2 d) at speed. Exact when the braking fits within that edge; the output trajectory
/// is re-timed exactly.
[[nodiscard]] double stopPenalty(float speed, double decel) {
  return std::abs(static_cast<double>(speed)) / (2.0 * decel);
}

/// What a motion in `direction` costs to start from a state reached at signed `speed`: the stop
/// when it changes direction (a turn in place always starts at rest), and the entry speed left.
struct Entry {
  double penalty = 0.0;
  float v_in = 0.0F;
};
[[nodiscard]] Entry entryFor(Direction direction, float speed, double decel) {
  if (direction == Direction::kForward && speed >= 0.0F) return {0.0, speed};
  if (direction == Direction::kReverse && speed <= 0.0F) return {0.0, -speed};
  return {stopPenalty(speed, decel), 0.0F};
}

/// An edge solved online from a virtual state: the robot's exact pose (forward and reverse spirals
/// to adapted lattice states, or a turn in place to each lattice heading) or that pose turned in
/// place (spirals from there).
struct StartEdge {
  std::uint32_t from = 0;
  std::uint32_t target = 0;
  double cost = 0.0;
  float v_end = 0.0F;  ///< signed: negative after a reverse edge
  Direction direction = Direction::kForward;
  std::vector<Primitive::Sample> poses;  ///< world coordinates
  /// Its last pose is still inside the footprint padding (the robot started there): edges out of
  /// `target` must be checked pose by pose, since their swaths leave out the cells of the padded
  /// footprint they start from.
  bool ends_in_margin = false;
};

/// The online edges of one plan. The robot's exact pose is the virtual start; turning in place
/// there to lattice heading k reaches virtual state `turned(k)`, whose spirals are solved only
/// when the search expands it and only towards states they could still improve.
class StartEdges {
 public:
  struct Context {
    const LatticeFrame* frame = nullptr;
    const LatticeMapData* data = nullptr;
    const EdgeLibrary* library = nullptr;
    TimeHeuristic* heuristic = nullptr;
    const RobotModel* robot = nullptr;
    const TerrainView* terrain = nullptr;
    RobotState start;
    int start_heading = 0;
    std::vector<CellIndex> sources;  ///< lattice points the spirals go from (their primitives)
    /// The same around the pose where a moving robot comes to rest (braking straight ahead).
    std::vector<CellIndex> stop_sources;
    Pose2 stop_pose;
    MotionFilter filter;
    std::uint32_t lattice_ids = 0;  ///< adapted lattice state ids below this; virtual ones from it
    int turn_max_bins = kNumHeadings / 2;
  };

  void reset(Context context) {
    c_ = std::move(context);
    edges_.clear();
    in_margin_.clear();
    tried_.clear();
    turns_from_stop_ = false;
  }
  /// The robot's exact pose: the search's start.
  [[nodiscard]] std::uint32_t virtualStart() const { return c_.lattice_ids; }
  /// The exact pose of a robot that is not moving forwards, about to drive backwards.
  [[nodiscard]] std::uint32_t reverseStart() const { return c_.lattice_ids + 1; }
  /// Where a moving robot comes to rest braking straight on (Context::stop_pose), for the motions
  /// that change its direction: a plan that reverses or turns in place while the robot moves first
  /// brakes, along the way it moves (else the robot would overshoot what it avoids).
  [[nodiscard]] std::uint32_t stopped() const { return c_.lattice_ids + 2; }
  /// The robot at rest (where it is, or where it stops) turned in place to lattice heading k.
  [[nodiscard]] std::uint32_t turned(int k) const {
    return c_.lattice_ids + 3 + static_cast<std::uint32_t>(k);
  }
  [[nodiscard]] static std::uint32_t virtualCount() { return 3 + kNumHeadings; }
  /// Below this speed (m/s) the robot counts as at rest: it changes direction where it is.
  static constexpr double kMoving = 0.05;
  [[nodiscard]] bool moving() const { return std::abs(c_.start.speed) > kMoving; }

  /// The edges from the robot's exact pose, solved up front: spirals on the way it moves (forwards
  /// unless it reverses now) from the pose, each to the adaptation that minimises free-ground
  /// duration + heuristic among the clear ones (the fastest kept per state), joins to the lattice
  /// points nearby, and the ways into the other virtual states: reverseStart() (a robot not moving
  /// forwards), stopped() (a moving robot braking) and, for a robot at rest, turns in place to the
  /// lattice headings. The spirals from those are solved only when the search expands them
  /// (expandVirtual): most plans never need them.
  void buildFromRobot() {
    expansion_.clear();
    const auto always = [](std::uint32_t, double) { return true; };
    const double v = c_.start.speed;
    const bool reverse_ok = c_.filter.reverse && c_.robot->reverse.enabled;
    const bool turns_ok = c_.filter.turn_in_place && c_.robot->turn_in_place;
    if (v >= -kMoving) {
      for (std::size_t k = 0; k < c_.sources.size(); ++k) {
        addSpirals(virtualStart(), c_.start.pose, v, c_.start_heading, c_.sources, k, Direction::kForward,
                   always);
      }
      if (reverse_ok || turns_ok)
        addJoins(virtualStart(), c_.start.pose, v, c_.sources, Direction::kForward, always);
    }
    if (reverse_ok && v <= kMoving) {
      StartEdge edge;
      edge.from = virtualStart();
      edge.target = reverseStart();
      edge.direction = Direction::kReverse;
      edge.cost = entryFor(Direction::kReverse, static_cast<float>(v), c_.robot->max_decel).penalty;
      edge.v_end = static_cast<float>(std::min(0.0, v));
      edge.poses.push_back({c_.start.pose, 0.0, 0.0});
      edges_.push_back(std::move(edge));
    }
    if (moving() && (turns_ok || (v > 0.0 ? reverse_ok : true))) {
      addBraking();
    } else if (turns_ok) {
      addTurns(virtualStart(), c_.start.pose);
    }
  }

  /// The spirals from a virtual state other than the start: backwards from the exact pose
  /// (reverseStart), from the sources around it; from where a moving robot stops (stopped), the
  /// other way than it moved, from the sources around that pose, and the turns in place there; or
  /// forwards from the pose turned to heading k, at rest, from the nearest lattice point (driving
  /// backwards after a turn in place is what turning the other way and driving forwards does,
  /// cheaper). Each is solved only when `wanted(target, lower bound of its cost)`, and once per
  /// plan (ARA*'s later iterations expand the same states again).
  template <class Wanted, class Emit>
  void expandVirtual(std::uint32_t s, Wanted&& wanted, Emit&& emit) {
    expansion_.clear();
    if (s == reverseStart()) {
      const double v = std::min(0.0, c_.start.speed);
      for (std::size_t k = 0; k < c_.sources.size(); ++k)
        addSpirals(s, c_.start.pose, v, c_.start_heading, c_.sources, k, Direction::kReverse, wanted);
      addJoins(s, c_.start.pose, v, c_.sources, Direction::kReverse, wanted);
    } else if (s == stopped()) {
      const Direction other = c_.start.speed > 0.0 ? Direction::kReverse : Direction::kForward;
      if (c_.filter.allows(other) && (other != Direction::kReverse || c_.robot->reverse.enabled)) {
        for (std::size_t k = 0; k < c_.stop_sources.size(); ++k)
          addSpirals(s, c_.stop_pose, 0.0, c_.start_heading, c_.stop_sources, k, other, wanted);
        addJoins(s, c_.stop_pose, 0.0, c_.stop_sources, other, wanted);
      }
      if (c_.filter.turn_in_place && c_.robot->turn_in_place && !turns_from_stop_) {
        addTurns(s, c_.stop_pose);
        turns_from_stop_ = true;
      }
      for (std::size_t e = 0; e < edges_.size(); ++e) {
        if (edges_[e].from == s && edges_[e].direction == Direction::kTurnInPlace) expansion_.push_back(e);
      }
    } else {
      const int k = static_cast<int>(s - turned(0));
      const Pose2& at = moving() ? c_.stop_pose : c_.start.pose;
      const auto& sources = moving() ? c_.stop_sources : c_.sources;
      addSpirals(s, {at.x, at.y, HeadingSet::angle(k)}, 0.0, k, sources, 0, Direction::kForward, wanted);
    }
    emitFastest(emit);
  }

  /// The edges leaving the virtual start (built by buildFromRobot), the fastest to each state.
  template <class Emit>
  void expandStart(Emit&& emit) {
    expansion_.clear();
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      if (edges_[e].from == virtualStart()) expansion_.push_back(e);
    }
    emitFastest(emit);
  }
  [[nodiscard]] bool empty() const { return edges_.empty(); }
  [[nodiscard]] bool endsInMargin(std::uint32_t s) const {
    return std::find(in_margin_.begin(), in_margin_.end(), s) != in_margin_.end();
  }
  /// The cheapest edge from `from` to `to` (what ARA* kept), or nullptr.
  [[nodiscard]] const StartEdge* find(std::uint32_t from, std::uint32_t to) const {
    const StartEdge* best = nullptr;
    for (const auto& e : edges_) {
      if (e.from == from && e.target == to && (best == nullptr || e.cost < best->cost)) best = &e;
    }
    return best;
  }
  /// A lower bound of the heuristic anywhere in the cell of the pose where a virtual state is
  /// (admissible there): the robot's, or where it stops.
  [[nodiscard]] double virtualHeuristic(std::uint32_t s) const {
    const Pose2& at = (s == stopped() || (s >= turned(0) && moving())) ? c_.stop_pose : c_.start.pose;
    const CostMap& map = c_.data->map();
    const CellIndex cell = map.worldToCell(at.x, at.y);
    if (!map.inBounds(cell.i, cell.j)) return 0.0;
    const double h = c_.heuristic->at(cell.i, cell.j);
    const double slack = std::numbers::sqrt2 * map.resolution() / c_.robot->max_speed;
    return std::isfinite(h) ? std::max(0.0, h - slack) : 0.0;
  }

 private:
  /// Emits the fastest of expansion_'s edges to each state (the first built among equals).
  template <class Emit>
  void emitFastest(Emit&& emit) {
    std::stable_sort(expansion_.begin(), expansion_.end(), [&](std::size_t a, std::size_t b) {
      return edges_[a].target != edges_[b].target ? edges_[a].target < edges_[b].target
                                                  : edges_[a].cost < edges_[b].cost;
    });
    for (std::size_t i = 0; i < expansion_.size(); ++i) {
      if (i == 0 || edges_[expansion_[i]].target != edges_[expansion_[i - 1]].target)
        emit(edges_[expansion_[i]]);
    }
  }

  /// Adds an edge (none is ever removed: `tried_` and `expansion_` refer to them by index).
  std::size_t keep(StartEdge edge) {
    if (edge.ends_in_margin) in_margin_.push_back(edge.target);
    edges_.push_back(std::move(edge));
    return edges_.size() - 1;
  }

  /// Turns in place from virtual state `from` (the robot at rest at `at`) to the lattice headings
  /// within turn_max_bins of the robot's: virtual states turned(k).
  void addTurns(std::uint32_t from, const Pose2& at) {
    for (int k = 0; k < kNumHeadings; ++k) {
      const int bins =
          std::abs(((k - c_.start_heading) % kNumHeadings + kNumHeadings + kNumHeadings / 2) % kNumHeadings -
                   kNumHeadings / 2);
      if (bins <= c_.turn_max_bins) addTurn(from, at, k);
    }
  }

  /// A turn in place at `at` to lattice heading k, checked along its sweep as evaluatePath checks
  /// it: virtual state turned(k).
  void addTurn(std::uint32_t from, const Pose2& at, int k) {
    const double total = normalizeAngle(HeadingSet::angle(k) - at.yaw);
    if (std::abs(total) < 1e-9) return;
    const int count =
        std::max(1, static_cast<int>(std::ceil(std::abs(total) / c_.data->checker().turnSampleStep())));
    StartEdge edge;
    edge.from = from;
    edge.target = turned(k);
    edge.direction = Direction::kTurnInPlace;
    MarginExit margin(c_.data->checker());
    AttitudeExit attitude(attitudeUse(at));
    for (int i = 0; i <= count; ++i) {
      const Pose2 p{at.x, at.y, normalizeAngle(at.yaw + total * i / count)};
      if (i == 0 ? margin.blocked(p) : margin.blockedTurning(p)) return;
      if (i > 0 && attitude.blocked(attitudeUse(p))) return;
      edge.poses.push_back({p, 0.0, 0.0});
    }
    // What follows a turn is held to the limits: it must end within them.
    if (attitude.leaving()) return;
    edge.cost = c_.robot->turnInPlaceDuration(total);
    edge.ends_in_margin = c_.data->checker().inCollision(edge.poses.back().pose);
    edges_.push_back(std::move(edge));
  }

  /// The robot braking at max_decel straight on the way it moves, to stopped() at rest.
  void addBraking() {
    const double v = c_.start.speed;
    const Pose2& p = c_.start.pose;
    const double length = v * v / (2.0 * c_.robot->max_decel);
    // A robot that cannot stop within the map's diagonal cannot stop on it (and the sample count
    // below stays an int).
    const CostMap& map = c_.data->map();
    if (!(length <= std::hypot(map.width(), map.height()) * map.resolution())) return;
    const double sense = v > 0.0 ? 1.0 : -1.0;
    const int count = std::max(1, static_cast<int>(std::ceil(length / (0.5 * map.resolution()))));
    StartEdge edge;
    edge.from = virtualStart();
    edge.target = stopped();
    edge.direction = v > 0.0 ? Direction::kForward : Direction::kReverse;
    MarginExit margin(c_.data->checker());
    AttitudeExit attitude(attitudeUse(p));
    for (int i = 0; i <= count; ++i) {
      const double d = sense * length * i / count;
      const Pose2 q{p.x + d * std::cos(p.yaw), p.y + d * std::sin(p.yaw), p.yaw};
      if (margin.blocked(q) || (i > 0 && attitude.blocked(attitudeUse(q)))) return;
      edge.poses.push_back({q, 0.0, length * i / count});
    }
    if (attitude.leaving()) return;
    edge.poses.back().pose = c_.stop_pose;
    edge.cost = std::abs(v) / c_.robot->max_decel * (v < 0.0 ? c_.robot->reverse.cost_factor : 1.0);
    edge.v_end = 0.0F;
    edge.ends_in_margin = c_.data->checker().inCollision(c_.stop_pose);
    edges_.push_back(std::move(edge));
  }

  /// The use of the attitude limits at a pose (0 off a terrain-aware search or without elevation).
  [[nodiscard]] double attitudeUse(const Pose2& pose) const {
    return c_.data->checker().terrainAware() ? c_.data->checker().attitudeUseAt(pose) : 0.0;
  }

  /// A lower bound of the time to drive `distance` metres from `v_in` under max_accel and at most
  /// `cap` m/s (without having to stop).
  [[nodiscard]] double leastTime(double distance, double v_in, double cap) const {
    const double a = c_.robot->max_accel;
    if (v_in >= cap) return distance / cap;
    const double ramp = (cap * cap - v_in * v_in) / (2.0 * a);
    if (distance <= ramp) return (std::sqrt(v_in * v_in + 2.0 * a * distance) - v_in) / a;
    return (cap - v_in) / a + (distance - ramp) / cap;
  }

  /// One online edge: the spiral from `rel` to `to` (both relative to lattice point `source`,
  /// whose centre is `origin`), driven in `direction`, checked pose by pose (MarginExit) and timed
  /// with the same forward / backward pass as library edges from the entry; its index in edges_,
  /// or -1 when it does not exist or is blocked.
  std::int64_t solve(std::uint32_t from, const Pose2& rel, const Pose2& to, const Vec2& origin,
                     CellIndex source, const Entry& entry, Direction direction, std::uint32_t target) {
    const CostMap& map = c_.data->map();
    const RobotModel& robot = *c_.robot;
    const bool reverse = direction == Direction::kReverse;
    double length = 0.0;
    auto poses = connect(rel, to, robot.maxCurvature(), map.resolution(), &length, reverse);
    if (poses.empty()) return -1;
    // The contacts relative to the source cell, as the library's edges have them.
    const MotionContacts contacts =
        c_.terrain->active() ? contactStencils(poses, robot, map.resolution()) : MotionContacts{};
    MarginExit margin(c_.data->checker());
    for (auto& p : poses) {
      p.pose.x += origin.x();
      p.pose.y += origin.y();
      if (margin.blocked(p.pose)) return -1;
    }
    Motion m;
    for (std::size_t i = 1; i < poses.size(); ++i) {
      const CellIndex cc = map.worldToCell(poses[i].pose.x, poses[i].pose.y);
      const double cap =
          reverse ? robot.reverseSpeedCap(poses[i].kappa) : robot.curvatureSpeedCap(poses[i].kappa);
      m.samples.push_back({static_cast<std::int16_t>(cc.i - source.i),
                           static_cast<std::int16_t>(cc.j - source.j),
                           static_cast<float>(length / static_cast<double>(poses.size() - 1)),
                           static_cast<float>(1.0 / cap), static_cast<float>(cap)});
    }
    const std::uint8_t* cells =
        map.cells().data() + static_cast<std::ptrdiff_t>(map.index(source.i, source.j));
    // From beyond the attitude limits (the robot slipped there, or stands inside the planning
    // margin's band): the leading poses may leave (AttitudeExit, as the evaluation allows).
    const AttitudeExit attitude(c_.terrain->active() ? attitudeUse(poses.front().pose) : 0.0);
    const EdgeGround ground{c_.terrain, &contacts, source.i, source.j,
                            attitude.leaving() ? attitude.allowance() : 0.0};
    const Timing timing =
        timeMotion(m, cells, map.width(), *c_.data, entry.v_in, static_cast<float>(robot.max_accel),
                   static_cast<float>(robot.max_decel), scratch_, c_.terrain->active() ? &ground : nullptr);
    if (!std::isfinite(timing.duration)) return -1;
    StartEdge edge;
    edge.from = from;
    edge.target = target;
    edge.cost = entry.penalty + (reverse ? robot.reverse.cost_factor : 1.0) * timing.duration;
    edge.v_end = reverse ? -timing.v_end : timing.v_end;
    edge.direction = direction;
    edge.ends_in_margin = c_.data->checker().inCollision(poses.back().pose);
    edge.poses = std::move(poses);
    return static_cast<std::int64_t>(keep(std::move(edge)));
  }

  /// Spirals from `pose` to the source lattice points themselves (unadapted, at the robot's heading
  /// and the two beside it) that lie at least kJoinAhead metres ahead of it (`direction` forward)
  /// or behind it (reverse). A plan that stops at a lattice point near the robot to turn in place
  /// or change direction there continues with them: the successors of the sources alone are too
  /// far once the robot is close to that point. (Forward-only plans never stop short of the goal,
  /// so they have none.)
  template <class Wanted>
  void addJoins(std::uint32_t from, const Pose2& pose, double speed, const std::vector<CellIndex>& sources,
                Direction direction, Wanted&& wanted) {
    // At least 0.3 m away, and past where the robot could stop.
    const double kJoinAhead = 0.3 + speed * speed / (2.0 * c_.robot->max_decel);
    const LatticeFrame& frame = *c_.frame;
    const CostMap& map = c_.data->map();
    const RobotModel& robot = *c_.robot;
    const bool reverse = direction == Direction::kReverse;
    const Entry entry = entryFor(direction, static_cast<float>(speed), robot.max_decel);
    const auto n_adapt = static_cast<std::uint32_t>(c_.library->adaptations().size());
    const int zero = c_.library->adaptations().zero();
    for (std::size_t k = 0; k < sources.size(); ++k) {
      const CellIndex source = sources[k];
      const Vec2 origin = map.cellCenter(source.i, source.j);
      const Vec2 d = origin - pose.position();
      const double ahead = std::cos(pose.yaw) * d.x() + std::sin(pose.yaw) * d.y();
      if (reverse ? ahead > -kJoinAhead : ahead < kJoinAhead) continue;
      const Pose2 rel{pose.x - origin.x(), pose.y - origin.y(), pose.yaw};
      const int lx = (source.i - frame.origin_i) / frame.step;
      const int ly = (source.j - frame.origin_j) / frame.step;
      for (int dk = -1; dk <= 1; ++dk) {
        const int heading = ((c_.start_heading + dk) % kNumHeadings + kNumHeadings) % kNumHeadings;
        const std::uint32_t target = frame.id(lx, ly, heading) * n_adapt + static_cast<std::uint32_t>(zero);
        // Keyed apart from the spirals along primitives (the top bit).
        const std::uint64_t key =
            (std::uint64_t{1} << 63) | (((static_cast<std::uint64_t>(from - c_.lattice_ids) * 8 + k) * 8 +
                                         static_cast<std::uint64_t>(dk + 1)) *
                                            2 +
                                        (reverse ? 1 : 0));
        if (const auto it = tried_.find(key); it != tried_.end()) {
          if (it->second >= 0) expansion_.push_back(static_cast<std::size_t>(it->second));
          continue;
        }
        const double bound =
            entry.penalty +
            (reverse ? robot.reverse.cost_factor : 1.0) *
                leastTime(d.norm(), entry.v_in, reverse ? robot.reverse.max_speed : robot.max_speed);
        if (!wanted(target, bound)) continue;
        const std::int64_t index = solve(from, rel, {0.0, 0.0, HeadingSet::angle(heading)}, origin, source,
                                         entry, direction, target);
        tried_.emplace(key, index);
        if (index >= 0) expansion_.push_back(static_cast<std::size_t>(index));
      }
    }
  }

  /// Spirals from `pose` (world, at signed `speed`) along the primitives of `direction` of source
  /// lattice point c_.sources[source_index] at `heading` (the pose taken relative to it), each to
  /// the adaptation that minimises the heuristic among those it can reach clear of obstacles (the
  /// unadapted one too), remembered per plan; the ones added or found again go to expansion_.
  template <class Wanted>
  void addSpirals(std::uint32_t from, const Pose2& pose, double speed, int heading,
                  const std::vector<CellIndex>& sources, std::size_t source_index, Direction direction,
                  Wanted&& wanted) {
    const CellIndex source = sources[source_index];
    const LatticeFrame& frame = *c_.frame;
    const CostMap& map = c_.data->map();
    const EdgeLibrary& lib = *c_.library;
    const RobotModel& robot = *c_.robot;
    const Vec2 origin = map.cellCenter(source.i, source.j);
    const Pose2 rel{pose.x - origin.x(), pose.y - origin.y(), pose.yaw};
    const double spacing = lib.controls().options().lattice_spacing;
    const double r = map.resolution();
    const int lx = (source.i - frame.origin_i) / frame.step;
    const int ly = (source.j - frame.origin_j) / frame.step;
    const int zero = lib.adaptations().zero();
    const auto n_adapt = static_cast<std::uint32_t>(lib.adaptations().size());
    const auto& prims = lib.controls().forHeading(heading);
    for (std::size_t pi = 0; pi < prims.size(); ++pi) {
      const Primitive& prim = prims[pi];
      if (prim.direction != direction || !c_.filter.allows(prim.direction)) continue;
      const int nx = lx + prim.dx;
      const int ny = ly + prim.dy;
      if (!frame.contains(nx, ny)) continue;
      const bool reverse = prim.direction == Direction::kReverse;
      const Entry entry = entryFor(prim.direction, static_cast<float>(speed), robot.max_decel);
      const CellIndex tc = frame.cell(frame.id(nx, ny, prim.end_heading));
      order_.clear();
      for (int b = 0; b < lib.adaptations().size(); ++b) {
        const CellIndex o = lib.adaptations().offset(prim.end_heading, b);
        const double h = c_.heuristic->at(tc.i + o.i, tc.j + o.j);
        if (std::isfinite(h)) order_.push_back({h, b});
      }
      std::sort(order_.begin(), order_.end());
      bool best_done = false;
      for (const auto& [h, b] : order_) {
        if (best_done && b != zero) continue;
        const CellIndex o = lib.adaptations().offset(prim.end_heading, b);
        const Pose2 to{prim.dx * spacing + o.i * r, prim.dy * spacing + o.j * r,
                       HeadingSet::angle(prim.end_heading)};
        const std::uint32_t target =
            frame.id(nx, ny, prim.end_heading) * n_adapt + static_cast<std::uint32_t>(b);
        // Whatever the spiral, it covers at least the chord, from the entry speed at the speed limit.
        const double chord = std::hypot(to.x - rel.x, to.y - rel.y);
        const double bound =
            entry.penalty +
            (reverse ? robot.reverse.cost_factor : 1.0) *
                leastTime(chord, entry.v_in, reverse ? robot.reverse.max_speed : robot.max_speed);
        const std::uint64_t key =
            (((static_cast<std::uint64_t>(from - c_.lattice_ids) * 8 + source_index) * 256 + pi) * 64) +
            static_cast<std::uint64_t>(b);
        if (const auto it = tried_.find(key); it != tried_.end()) {
          if (it->second < 0) continue;  // no clear spiral to it
          expansion_.push_back(static_cast<std::size_t>(it->second));
          if (b == zero) break;
          best_done = true;
          continue;
        }
        if (!wanted(target, bound)) {
          if (b == zero) break;
          best_done = true;
          continue;
        }
        const std::int64_t index = solve(from, rel, to, origin, source, entry, prim.direction, target);
        tried_.emplace(key, index);
        if (index < 0) continue;
        expansion_.push_back(static_cast<std::size_t>(index));
        if (b == zero) break;
        best_done = true;
      }
    }
  }

  Context c_;
  std::vector<StartEdge> edges_;
  /// Per plan: the spirals solved, by (virtual state, source, primitive, adaptation): the edge's
  /// index, or -1 when none is clear.
  std::unordered_map<std::uint64_t, std::int64_t> tried_;
  std::vector<std::size_t> expansion_;    ///< edges of the expansion in progress
  bool turns_from_stop_ = false;          ///< stopped()'s turns in place are built
  std::vector<std::uint32_t> in_margin_;  ///< targets of online edges that end inside the padding
  std::vector<std::pair<double, int>> order_;
  TimingScratch scratch_;
};

/// KEASL's search graph. A state is a lattice state with one of its adaptations, id =
/// lattice id * |O| + adaptation, plus the virtual states of StartEdges (the robot's exact pose,
/// and that pose turned in place to each lattice heading). From each state every primitive the
/// filter allows leads to the end adaptation that minimises the edge's free-ground cost plus the
/// heuristic at the adapted pose among the clear ones (the unadapted end included, so every
/// plain-lattice transition that is clear has an edge); a turn in place only to an adaptation at
/// the same position. Geometry never changes once a state exists, so anytime paths stay
/// continuous. A state carries its signed arrival speed; a motion that changes direction starts
/// at rest, after the time it takes to stop.
class KeaslGraph {
 public:
  KeaslGraph(const LatticeFrame& frame, const LatticeMapData& data, const EdgeLibrary& library,
             TimeHeuristic& h, NodeScratch& nodes, StartEdges& starts, const GoalRegion& goal,
             const RobotModel& robot, MotionFilter filter, const TerrainView& terrain, EdgeCheckCache& checks)
      : frame_(frame),
        data_(data),
        checks_(checks),
        terrain_(terrain),
        library_(library),
        heuristic_(h),
        nodes_(nodes),
        starts_(starts),
        n_adapt_(static_cast<std::uint32_t>(library.adaptations().size())),
        goal_(goal),
        filter_(filter),
        accel_(static_cast<float>(robot.max_accel)),
        decel_(static_cast<float>(robot.max_decel)),
        max_speed_(static_cast<float>(robot.max_speed)),
        reverse_speed_(static_cast<float>(robot.reverse.max_speed)) {}

  [[nodiscard]] static std::size_t stateCount(const LatticeFrame& frame, const EdgeLibrary& library) {
    return latticeIds(frame, library) + StartEdges::virtualCount();
  }
  [[nodiscard]] static std::uint32_t latticeIds(const LatticeFrame& frame, const EdgeLibrary& library) {
    return static_cast<std::uint32_t>(frame.numStates() *
                                      static_cast<std::size_t>(library.adaptations().size()));
  }
  [[nodiscard]] std::size_t numStates() const { return stateCount(frame_, library_); }
  [[nodiscard]] std::uint32_t virtualStart() const { return starts_.virtualStart(); }
  [[nodiscard]] bool isVirtual(std::uint32_t s) const { return s >= starts_.virtualStart(); }
  [[nodiscard]] std::uint32_t id(std::uint32_t lattice, int a) const {
    return lattice * n_adapt_ + static_cast<std::uint32_t>(a);
  }
  [[nodiscard]] std::uint32_t lattice(std::uint32_t s) const { return s / n_adapt_; }
  [[nodiscard]] int adaptation(std::uint32_t s) const { return static_cast<int>(s % n_adapt_); }

  [[nodiscard]] CellIndex adaptedCell(std::uint32_t s) const {
    const std::uint32_t l = lattice(s);
    const CellIndex c = frame_.cell(l);
    const CellIndex o = library_.adaptations().offset(frame_.heading(l), adaptation(s));
    return {c.i + o.i, c.j + o.j};
  }
  double heuristic(std::uint32_t s) {
    if (s == virtualStart()) return 0.0;
    if (isVirtual(s)) return starts_.virtualHeuristic(s);
    const CellIndex c = adaptedCell(s);
    return heuristic_.at(c.i, c.j);
  }
  [[nodiscard]] bool isGoal(std::uint32_t s) const {
    if (isVirtual(s)) return false;
    const CellIndex c = adaptedCell(s);
    if (!data_.map().inBounds(c.i, c.j)) return false;
    return goal_.contains(data_.map().cellCenter(c.i, c.j), frame_.heading(lattice(s)));
  }
  void onAccepted(std::uint32_t t) { nodes_.set(t, pending_speed_, pending_length_); }
  /// Only motions in `direction` leave `start` (a lattice start for a moving robot).
  void restrictStart(std::uint32_t start, Direction direction) {
    restricted_start_ = start;
    start_direction_ = direction;
  }
  void beginIteration() { ++nodes_.iteration; }
  /// Recombination at the lattice state (the design's node identity): a state whose lattice state
  /// was already expanded in this iteration, through any adaptation, at no higher g is not
  /// expanded again, so the search does close to one expansion per lattice state. (Always
  /// expanding the unadapted states as well, tried first, planned durations 0.01 % shorter in
  /// 1.25 x the time, bench/keasl_bench.cpp.)
  void onExpand(std::uint32_t s, double g) {
    skip_ = false;
    if (isVirtual(s)) return;
    const std::uint32_t l = lattice(s);
    NodeScratch::Expansion& e = nodes_.expanded[l];
    const bool seen = e.stamp == nodes_.iteration;
    if (seen && e.g <= g) {
      skip_ = true;
      return;
    }
    if (!seen || g < e.g) {
      e = {g, nodes_.iteration};
    }
  }

  template <class F>
  void forEachSuccessor(std::uint32_t s, F&& f) {
    const auto emit = [&](const StartEdge& e) {
      pending_speed_ = e.v_end;
      pending_length_ = e.poses.size() > 1 ? static_cast<float>(e.poses.back().s) : 1e30F;
      f(e.target, e.cost);
    };
    if (s == virtualStart()) {
      starts_.expandStart(emit);
      return;
    }
    if (isVirtual(s)) {
      starts_.expandVirtual(
          s,
          [&](std::uint32_t t, double bound) {
            return f.improves(t, bound) && bound + heuristic(t) < f.budget();
          },
          emit);
      return;
    }
    if (skip_) return;
    const std::uint32_t l = lattice(s);
    const int k = frame_.heading(l);
    const int lx = frame_.lx(l);
    const int ly = frame_.ly(l);
    const int a = adaptation(s);
    const float v_arrival = nodes_.get(s);
    // A change of direction here needs the room to stop within the edge the robot arrived by.
    const bool can_stop = v_arrival * v_arrival <= 2.0F * decel_ * nodes_.roomToStop(s) + 1e-4F;
    const CellIndex c = frame_.cell(l);
    const bool in_margin = starts_.endsInMargin(s);
    const CostMap& map = data_.map();
    const std::uint8_t* cells = map.cells().data() + static_cast<std::ptrdiff_t>(map.index(c.i, c.j));
    const auto w = static_cast<std::ptrdiff_t>(map.width());
    const auto& prims = library_.controls().forHeading(k);
    const bool restricted = s == restricted_start_;
    // The successors' search records and heuristic cells are scattered over memory: fetched for
    // all primitives first, they arrive while the earlier ones are costed.
    for (const auto& prim : prims) {
      const int nx = lx + prim.dx;
      const int ny = ly + prim.dy;
      if (!frame_.contains(nx, ny)) continue;
      const std::uint32_t tl = frame_.id(nx, ny, prim.end_heading);
      f.prefetch(id(tl, 0));
      f.prefetch(id(tl, static_cast<int>(n_adapt_) - 1));
      const CellIndex tc = frame_.cell(tl);
      heuristic_.prefetch(tc.i, tc.j);
    }
    for (std::size_t p = 0; p < prims.size(); ++p) {
      if (!filter_.allows(prims[p].direction)) continue;
      if (restricted && prims[p].direction != start_direction_) continue;
      const int nx = lx + prims[p].dx;
      const int ny = ly + prims[p].dy;
      if (!frame_.contains(nx, ny)) continue;
      const Entry entry = entryFor(prims[p].direction, v_arrival, decel_);
      if (entry.penalty > 0.0 && !can_stop) continue;
      // min_cost bounds edges entered at up to their direction's speed limit.
      const bool may_skip =
          entry.v_in <= (prims[p].direction == Direction::kReverse ? reverse_speed_ : max_speed_);
      const std::uint32_t tl = frame_.id(nx, ny, prims[p].end_heading);
      const CellIndex tc = frame_.cell(tl);
      // The best adaptation among those whose edge could still lower the successor's g (an edge
      // that cannot is neither scored, checked nor timed) and is clear.
      candidates_.clear();
      const auto [first_head, last_head] = library_.heads(k, p, a);
      const double budget = f.budget();
      for (const EdgeHead* e = first_head; e != last_head; ++e) {
        const double bound = entry.penalty + static_cast<double>(e->min_cost);
        if (may_skip && !f.improves(id(tl, e->b), bound)) continue;
        const CellIndex o = library_.adaptations().offset(prims[p].end_heading, e->b);
        const double h = heuristic_.at(tc.i + o.i, tc.j + o.j);
        // Nor one that could not lead below the best solution's cost (ARA* would never expand its
        // successor).
        if (may_skip && bound + h >= budget) continue;
        if (std::isfinite(h)) candidates_.push_back({static_cast<double>(e->free_cost) + h, e->b, h});
      }
      std::sort(candidates_.begin(), candidates_.end());
      for (const auto& [score, b, h] : candidates_) {
        const AdaptedEdge& e = library_.edge(k, p, a, b);
        const Motion& m = e.motion;
        if (in_margin ? leavingMarginBlocked(m, c) : blocked(s, static_cast<int>(p * n_adapt_) + b, m, c))
          continue;
        pending_length_ = static_cast<float>(m.length);
        if (m.direction == Direction::kTurnInPlace) {
          if (!terrain_.allFeasible(e.contacts, c.i, c.j)) continue;
          pending_speed_ = 0.0F;
          f(id(tl, b), entry.penalty + static_cast<double>(m.turn_duration));
          break;
        }
        const EdgeGround ground{&terrain_, &e.contacts, c.i, c.j};
        // The edge is of no use from the cost at which it no longer lowers the successor's g, or
        // would give it a key no lower than the best solution's (as the budget test above).
        const double useless_from = std::min(f.improvesBelow(id(tl, b)), budget - h);
        const GiveUp give_up{e.rest_time.data(),
                             (useless_from - entry.penalty) / static_cast<double>(m.cost_factor)};
        const Timing timing = timeMotion(m, cells, w, data_, entry.v_in, accel_, decel_, scratch_,
                                         terrain_.active() ? &ground : nullptr, &give_up);
        if (std::isfinite(timing.duration)) {
          const bool reverse = m.direction == Direction::kReverse;
          pending_speed_ = reverse ? -timing.v_end : timing.v_end;
          f(id(tl, b), entry.penalty + static_cast<double>(m.cost_factor) * timing.duration);
        }
        break;
      }
    }
  }

 private:
  /// motionBlocked of edge `slot` of lattice state `s` (from cell c), kept across plans.
  [[nodiscard]] bool blocked(std::uint32_t s, int slot, const Motion& m, CellIndex c) {
    if (const int kept = checks_.lookup(s, slot, c); kept >= 0) return kept != 0;
    const bool result = data_.motionBlocked(m, c.i, c.j);
    checks_.store(s, slot, c, result);
    return result;
  }
  /// An edge out of a state inside the padding, checked pose by pose from there (MarginExit).
  [[nodiscard]] bool leavingMarginBlocked(const Motion& m, CellIndex from) const {
    const Vec2 origin = data_.map().cellCenter(from.i, from.j);
    MarginExit margin(data_.checker());
    return std::any_of(m.poses.begin(), m.poses.end(), [&](const Primitive::Sample& p) {
      return margin.blocked({p.pose.x + origin.x(), p.pose.y + origin.y(), p.pose.yaw});
    });
  }

  const LatticeFrame& frame_;
  const LatticeMapData& data_;
  EdgeCheckCache& checks_;
  const TerrainView& terrain_;
  const EdgeLibrary& library_;
  TimeHeuristic& heuristic_;
  NodeScratch& nodes_;
  StartEdges& starts_;
  std::uint32_t n_adapt_;
  GoalRegion goal_;
  MotionFilter filter_;
  float accel_;
  float decel_;
  float max_speed_;
  float reverse_speed_;
  float pending_speed_ = 0.0F;
  float pending_length_ = 1e30F;
  bool skip_ = false;
  std::uint32_t restricted_start_ = std::numeric_limits<std::uint32_t>::max();
  Direction start_direction_ = Direction::kForward;
  /// An edge worth timing: its free-ground cost plus the heuristic at its end (the order it is
  /// tried in, then b), its end adaptation, and that heuristic.
  struct Candidate {
    double score;
    int b;
    double h;
    bool operator<(const Candidate& o) const { return score != o.score ? score < o.score : b < o.b; }
  };
  std::vector<Candidate> candidates_;
  TimingScratch scratch_;
};

class KeaslContext final : public LatticeContextBase<EdgeLibrary> {
 public:
  explicit KeaslContext(std::shared_ptr<const SharedKeasl> shared)
      : LatticeContextBase("keasl", shared->robot, shared->settings.lattice, shared->libraries,
                           shared->settings.terrain_aware),
        shared_(std::move(shared)) {}

  Status plan(const PlanRequest& request, const StopCondition& stop, PlanResult& result) override {
    return guard(planName().c_str(), [&] { return planImpl(request, stop, result); });
  }
  void reset() override {
    terrain_.reset();
    terrain_map_.reset();
    LatticeContextBase::reset();
  }

 private:
  /// The lattice points the robot's online start edges leave from: its own cell when that is one;
  /// off the lattice (world-anchored) the nearest and the others of the 2 x 2 block around it, as
  /// from a pose up to 0.7 m off a point fewer spirals to that point's successors close.
  static std::vector<CellIndex> startSources(const LatticeFrame& frame, CellIndex start_cell,
                                             CellIndex nearest) {
    std::vector<CellIndex> sources{nearest};
    if (nearest.i == start_cell.i && nearest.j == start_cell.j) return sources;
    const int i0 = (start_cell.i - frame.origin_i) / frame.step;
    const int j0 = (start_cell.j - frame.origin_j) / frame.step;
    for (const int li : {i0, i0 + 1}) {
      for (const int lj : {j0, j0 + 1}) {
        if (!frame.contains(li, lj)) continue;
        const CellIndex c = frame.cell(frame.id(li, lj, 0));
        if (c.i != nearest.i || c.j != nearest.j) sources.push_back(c);
      }
    }
    return sources;
  }

  Status planImpl(const PlanRequest& request, const StopCondition& caller_stop, PlanResult& result) {
    if (auto st = beginPlan(request, result); !st.ok()) return st;
    const CostMap& map = *request.map;
    const EdgeLibrary& lib = *tables_;
    const CellIndex start_cell = map.worldToCell(request.start.pose.x, request.start.pose.y);
    const int start_heading = HeadingSet::nearest(request.start.pose.yaw);
    const LatticeFrame frame = shared_->settings.world_anchor
                                   ? LatticeFrame::worldAnchored(map, lib.cellsPerLatticeStep())
                                   : LatticeFrame::anchoredAt(map, lib.cellsPerLatticeStep(), start_cell);
    const auto [start_lx, start_ly] = frame.nearestPoint(start_cell);
    const std::uint32_t lattice_start = frame.id(start_lx, start_ly, start_heading);
    const CellIndex start_node = frame.cell(lattice_start);
    if (auto st = resetHeuristic(request, result, caller_stop); !st.ok()) return st;
    nodes_.prepare(KeaslGraph::stateCount(frame, lib), frame.numStates());
    prepareEdgeChecks(KeaslGraph::latticeIds(frame, lib), lib.edgesPerState(), lib.reachCells(), frame);
    const TerrainView& terrain = terrainOf(data());
    StartEdges::Context sc;
    sc.frame = &frame;
    sc.data = &data();
    sc.library = &lib;
    sc.heuristic = &heuristic_;
    sc.robot = &shared_->robot;
    sc.terrain = &terrain;
    sc.start = request.start;
    sc.start_heading = start_heading;
    sc.sources = startSources(frame, start_cell, start_node);
    // Where the robot stops braking straight on (the pose itself when it is at rest).
    const double v = request.start.speed;
    const double braking = std::abs(v) > StartEdges::kMoving
                               ? (v > 0.0 ? 1.0 : -1.0) * v * v / (2.0 * shared_->robot.max_decel)
                               : 0.0;
    sc.stop_pose = {request.start.pose.x + braking * std::cos(request.start.pose.yaw),
                    request.start.pose.y + braking * std::sin(request.start.pose.yaw),
                    request.start.pose.yaw};
    sc.stop_sources = sc.sources;
    if (braking != 0.0 && map.containsWorld(sc.stop_pose.x, sc.stop_pose.y)) {
      const CellIndex stop_cell = map.worldToCell(sc.stop_pose.x, sc.stop_pose.y);
      const auto [sx, sy] = frame.nearestPoint(stop_cell);
      sc.stop_sources = startSources(frame, stop_cell, frame.cell(frame.id(sx, sy, 0)));
    }
    sc.filter = request.motions;
    sc.lattice_ids = KeaslGraph::latticeIds(frame, lib);
    sc.turn_max_bins = shared_->settings.lattice.controls.turn_max_bins;
    starts_.reset(std::move(sc));
    starts_.buildFromRobot();
    // Without any online start edge (a pose the spirals cannot leave), start from the lattice state.
    const bool exact_start = !starts_.empty() || data().footprintBlocked(lib.startFootprint(start_heading),
                                                                         start_node.i, start_node.j);
    KeaslGraph graph(frame, data(), lib, heuristic_, nodes_, starts_,
                     shared_->settings.lattice.goalRegion(request.goal), shared_->robot, request.motions,
                     terrain, edge_checks_);
    std::uint32_t start = graph.virtualStart();
    if (!exact_start) {
      start = graph.id(lattice_start, lib.adaptations().zero());
      nodes_.set(start, static_cast<float>(request.start.speed));
      // A moving robot's first motion goes on the way it moves (it cannot change direction where
      // it is; it brakes within that first edge if the plan changes direction after it).
      if (std::abs(request.start.speed) > StartEdges::kMoving) {
        graph.restrictStart(start, request.start.speed > 0.0 ? Direction::kForward : Direction::kReverse);
      }
    }
    const auto assemble = [&](const std::vector<std::uint32_t>& states) {
      return this->assemble(graph, frame, map, states);
    };
    const auto position = [&](std::uint32_t s) -> std::optional<Vec2> {
      if (graph.isVirtual(s)) return std::nullopt;
      return worldOf(graph, map, s);
    };
    return searchAndAccept(graph, start, request, assemble, position, result);
  }

  [[nodiscard]] static Vec2 worldOf(const KeaslGraph& graph, const CostMap& map, std::uint32_t s) {
    const CellIndex c = graph.adaptedCell(s);
    return map.cellCenter(c.i, c.j);
  }

  /// The adapted path's poses in world coordinates, with arc length, curvature and direction.
  Trajectory assemble(const KeaslGraph& graph, const LatticeFrame& frame, const CostMap& map,
                      const std::vector<std::uint32_t>& states) const {
    const EdgeLibrary& lib = *tables_;
    Trajectory traj;
    double s0 = 0.0;
    auto append = [&](const std::vector<Primitive::Sample>& poses, const Vec2& at, Direction direction) {
      for (std::size_t p = traj.points.empty() ? 0 : 1; p < poses.size(); ++p) {
        TrajectoryPoint q;
        q.x = at.x() + poses[p].pose.x;
        q.y = at.y() + poses[p].pose.y;
        q.yaw = poses[p].pose.yaw;
        q.kappa = poses[p].kappa;
        q.s = s0 + poses[p].s;
        q.direction = direction;
        traj.points.push_back(q);
      }
      s0 = traj.points.back().s;
    };
    for (std::size_t k = 0; k + 1 < states.size(); ++k) {
      const std::uint32_t from = states[k];
      const std::uint32_t to = states[k + 1];
      if (graph.isVirtual(from)) {
        if (const StartEdge* e = starts_.find(from, to)) append(e->poses, Vec2::Zero(), e->direction);
        continue;
      }
      const std::uint32_t lf = graph.lattice(from);
      const std::uint32_t lt = graph.lattice(to);
      const int heading = frame.heading(lf);
      const auto& prims = lib.controls().forHeading(heading);
      for (std::size_t p = 0; p < prims.size(); ++p) {
        if (frame.lx(lf) + prims[p].dx != frame.lx(lt) || frame.ly(lf) + prims[p].dy != frame.ly(lt) ||
            prims[p].end_heading != frame.heading(lt)) {
          continue;
        }
        const auto& e = lib.edge(heading, p, graph.adaptation(from), graph.adaptation(to));
        const CellIndex c = frame.cell(lf);
        append(e.motion.poses, map.cellCenter(c.i, c.j), e.motion.direction);
        break;
      }
    }
    if (traj.points.empty() && !states.empty() && !graph.isVirtual(states.front())) {
      TrajectoryPoint q;
      const Vec2 c = worldOf(graph, map, states.front());
      q.x = c.x();
      q.y = c.y();
      q.yaw = HeadingSet::angle(frame.heading(graph.lattice(states.front())));
      traj.points.push_back(q);
    }
    return traj;
  }

  [[nodiscard]] std::size_t extraContextBytes() const override {
    return nodes_.bytes() + (terrain_ ? terrain_->bytes() : 0);
  }

  std::shared_ptr<const SharedKeasl> shared_;
  /// The ground's view for this map, built once per map object (its tiles are a pass over the
  /// map); holding the map keeps its address from being reused by the next one.
  const TerrainView& terrainOf(const LatticeMapData& data) {
    if (!terrain_ || terrain_map_ != data.checker().mapPtr()) {
      terrain_map_ = data.checker().mapPtr();
      terrain_ = std::make_unique<TerrainView>(*terrain_map_, shared_->robot, data.checker().terrainAware());
    }
    return *terrain_;
  }

  NodeScratch nodes_;
  StartEdges starts_;
  std::shared_ptr<const CostMap> terrain_map_;
  std::unique_ptr<TerrainView> terrain_;
};

std::vector<ParameterDescription> keaslParameters() {
  auto params = latticeParameterDescriptions();
  using T = ParameterType;
  params.push_back({"lateral_offsets",
                    T::kDoubleList,
                    std::vector<double>{-2.0, 0.0, 2.0},
                    "node adaptations sideways in the heading frame, in whole map cells (must include 0)",
                    -10.0,
                    10.0,
                    {}});
  params.push_back({"longitudinal_offsets",
                    T::kDoubleList,
                    std::vector<double>{0.0},
                    "node adaptations along the heading, in whole map cells (must include 0)",
                    -10.0,
                    10.0,
                    {}});
  params.push_back(
      {"lattice_anchor",
       T::kString,
       std::string("world"),
       "'world': lattice points on a grid fixed in the world (the same lattice every cycle), joined "
       "from the robot's exact pose; 'robot': anchored on the robot's cell, moving with it",
       {},
       {},
       {"world", "robot"}});
  params.push_back({"min_terrain_speed",
                    T::kDouble,
                    0.0,
                    "speed (m/s) at the highest traversal cost, the terrain-speed mapping falling linearly "
                    "from max_speed; 0 keeps the robot's",
                    0.0,
                    50.0,
                    {}});
  params.push_back({"terrain_aware",
                    T::kBool,
                    true,
                    "on maps with elevation, hold every pose to the robot's attitude limits and time edges "
                    "under the attitude's speed limit and the slope's acceleration and braking; false plans "
                    "on the cost map alone (a 2D KEASL)",
                    {},
                    {},
                    {}});
  params.push_back(
      {"reuse_edge_checks",
       T::kBool,
       true,
       "keep the collision results of the lattice's edges across plans on maps of the same grid "
       "(world-anchored lattice), checking again only the edges within reach of a cell whose blocking "
       "changed (the same results, hence the same plans; off: every edge checked in every plan)",
       {},
       {},
       {}});
  params.push_back(
      {"attitude_margin",
       T::kDouble,
       0.9,
       "plans use at most this fraction of the robot's attitude limits (sin roll / sin max_roll, "
       "tan pitch / tan max_pitch), leaving room for tracking error and slip: the limits it plans "
       "with are asin(m sin max_roll) and atan(m tan max_pitch)",
       0.1,
       1.0,
       {}});
  return params;
}

std::vector<int> wholeCells(const std::vector<double>& values, const std::string& name) {
  std::vector<int> out;
  bool zero = false;
  for (const double v : values) {
    if (std::abs(v - std::round(v)) > 1e-9)
      throw Error(name + " must hold whole numbers of cells, got " + std::to_string(v));
    out.push_back(static_cast<int>(std::lround(v)));
    zero = zero || out.back() == 0;
  }
  if (!zero) throw Error(name + " must include 0 (the unadapted node)");
  std::sort(out.begin(), out.end());
  if (std::adjacent_find(out.begin(), out.end()) != out.end()) throw Error(name + " has a repeated offset");
  return out;
}

class Keasl final : public SearchSpace {
 public:
  [[nodiscard]] std::string typeName() const override { return "keasl"; }
  [[nodiscard]] std::vector<ParameterDescription> describeParameters() const override {
    return keaslParameters();
  }

  Status configure(const RobotModel& robot, const ParameterMap& parameters) override {
    return guard("keasl.configure", [&] {
      if (shared_) return failedPrecondition("keasl is already configured");
      std::optional<ResolvedParameters> resolved;
      if (auto st = validateConfiguration(robot, describeParameters(), parameters, resolved); !st.ok())
        return st;
      const ResolvedParameters& values = *resolved;
      auto shared = std::make_shared<SharedKeasl>();
      shared->robot = robot;
      if (const double v = values.getDouble("min_terrain_speed"); v > 0.0)
        shared->robot.min_terrain_speed = v;
      if (auto problem = shared->robot.validate(); !problem.empty()) return invalidArgument(problem);
      shared->settings.lattice = parseLatticeSettings(values, shared->robot);
      shared->settings.world_anchor = values.getString("lattice_anchor") == "world";
      shared->settings.terrain_aware = values.getBool("terrain_aware");
      shared->settings.lattice.reuse_edge_checks = values.getBool("reuse_edge_checks");
      // The limits it plans with, inside the robot's (the speed limit's curve follows them).
      const double m = values.getDouble("attitude_margin");
      shared->robot.terrain.max_roll = std::asin(m * std::sin(robot.terrain.max_roll));
      shared->robot.terrain.max_pitch = std::atan(m * std::tan(robot.terrain.max_pitch));
      shared->settings.lateral_cells = wholeCells(values.getDoubleList("lateral_offsets"), "lateral_offsets");
      shared->settings.longitudinal_cells =
          wholeCells(values.getDoubleList("longitudinal_offsets"), "longitudinal_offsets");
      if (shared->settings.lateral_cells.size() * shared->settings.longitudinal_cells.size() > 64) {
        return invalidArgument("lateral_offsets x longitudinal_offsets must have at most 64 adaptations");
      }
      shared->controls = ControlSet::generate(shared->settings.lattice.controls);
      shared->adaptations =
          AdaptationSet(shared->settings.lateral_cells, shared->settings.longitudinal_cells);
      if (auto st = checkPrecomputeResolution(shared->settings.lattice); !st.ok()) return st;
      if (const double r = shared->settings.lattice.precompute_resolution; r > 0.0)
        (void)shared->libraries.get(r);
      shared_ = std::move(shared);
      return Status::success();
    });
  }

  Status createContext(std::unique_ptr<SearchContext>& context) const override {
    return guard("keasl.createContext", [&] {
      if (!shared_) return failedPrecondition("keasl: configure() was not called");
      context = std::make_unique<KeaslContext>(shared_);
      return Status::success();
    });
  }

 private:
  std::shared_ptr<const SharedKeasl> shared_;
};

}  // namespace
}  // namespace tseasl::keasl

TSEASL_EXPORT_SEARCH_SPACE(
    tseasl::keasl::Keasl, "keasl",
    "Kinodynamic efficiently adaptive state lattice: adapted nodes, precomputed edges, duration cost")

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
#include <unordered_map>

namespace tseasl::keasl {
namespace {

using namespace tseasl::plugin;

struct KeaslSettings {
  LatticeSettings lattice;
  bool world_anchor = true;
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
/// parent ARA* accepted), valid where stamp == the search id.
struct NodeScratch {
  std::vector<float> speed;
  std::vector<std::uint32_t> stamp;
  std::uint32_t search = 0;
  // Per lattice state: the lowest g at which one of its states was expanded in the current
  // ARA* iteration (valid where expanded_stamp == iteration).
  std::vector<double> expanded_g;
  std::vector<std::uint32_t> expanded_stamp;
  std::uint32_t iteration = 0;

  void prepare(std::size_t n, std::size_t lattice_states) {
    if (stamp.size() != n || search == 0xffffffffU || iteration > 0xfffffff0U) {
      speed.assign(n, 0.0F);
      stamp.assign(n, 0);
      search = 0;
      expanded_g.assign(lattice_states, 0.0);
      expanded_stamp.assign(lattice_states, 0);
      iteration = 0;
    }
    ++search;
  }
  void set(std::uint32_t s, float v) {
    speed[s] = v;
    stamp[s] = search;
  }
  [[nodiscard]] float get(std::uint32_t s) const { return stamp[s] == search ? speed[s] : 0.0F; }
};

/// An edge from the robot's exact pose to an adapted lattice state, solved online (first
/// expansion only).
struct StartEdge {
  std::uint32_t target = 0;
  double duration = 0.0;
  float v_end = 0.0F;
  std::vector<Primitive::Sample> poses;  ///< world coordinates
  /// Its last pose is still inside the footprint padding (the robot started there): edges out of
  /// `target` must be checked pose by pose, since their swaths leave out the cells of the padded
  /// footprint they start from.
  bool ends_in_margin = false;
};

/// KEASL's search graph. A state is a lattice state with one of its adaptations, id =
/// lattice id * |O| + adaptation (plus one virtual state for the robot's exact pose). From each
/// state every primitive leads to the end adaptation that minimises the edge's free-ground
/// duration plus the heuristic at the adapted pose among the clear ones (the unadapted end
/// included, so every plain-lattice transition that is clear has an edge). Geometry never changes
/// once a state exists, so anytime paths stay continuous.
class KeaslGraph {
 public:
  KeaslGraph(const LatticeFrame& frame, const LatticeMapData& data, const EdgeLibrary& library,
             TimeHeuristic& h, NodeScratch& nodes, const std::vector<StartEdge>& start_edges,
             const GoalRegion& goal, const RobotModel& robot)
      : frame_(frame),
        data_(data),
        library_(library),
        heuristic_(h),
        nodes_(nodes),
        start_edges_(start_edges),
        n_adapt_(static_cast<std::uint32_t>(library.adaptations().size())),
        goal_(goal),
        accel_(static_cast<float>(robot.max_accel)),
        decel_(static_cast<float>(robot.max_decel)),
        max_speed_(static_cast<float>(robot.max_speed)) {
    for (const auto& e : start_edges) {
      if (e.ends_in_margin) in_margin_.push_back(e.target);
    }
  }

  [[nodiscard]] static std::size_t stateCount(const LatticeFrame& frame, const EdgeLibrary& library) {
    return frame.numStates() * static_cast<std::size_t>(library.adaptations().size()) + 1;
  }
  [[nodiscard]] std::size_t numStates() const { return stateCount(frame_, library_); }
  [[nodiscard]] std::uint32_t virtualStart() const { return static_cast<std::uint32_t>(numStates() - 1); }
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
    const CellIndex c = adaptedCell(s);
    return heuristic_.at(c.i, c.j);
  }
  [[nodiscard]] bool isGoal(std::uint32_t s) const {
    if (s == virtualStart()) return false;
    const CellIndex c = adaptedCell(s);
    if (!data_.map().inBounds(c.i, c.j)) return false;
    return goal_.contains(data_.map().cellCenter(c.i, c.j), frame_.heading(lattice(s)));
  }
  void onAccepted(std::uint32_t t) { nodes_.set(t, pending_speed_); }
  void beginIteration() { ++nodes_.iteration; }
  /// Recombination at the lattice state (the design's node identity): a state whose lattice state
  /// was already expanded in this iteration, through any adaptation, at no higher g is not
  /// expanded again, so the search does close to one expansion per lattice state. (Always
  /// expanding the unadapted states as well, tried first, planned durations 0.01 % shorter in
  /// 1.25 x the time, bench/keasl_bench.cpp.)
  void onExpand(std::uint32_t s, double g) {
    skip_ = false;
    if (s == virtualStart()) return;
    const std::uint32_t l = lattice(s);
    const bool seen = nodes_.expanded_stamp[l] == nodes_.iteration;
    if (seen && nodes_.expanded_g[l] <= g) {
      skip_ = true;
      return;
    }
    if (!seen || g < nodes_.expanded_g[l]) {
      nodes_.expanded_g[l] = g;
      nodes_.expanded_stamp[l] = nodes_.iteration;
    }
  }

  template <class F>
  void forEachSuccessor(std::uint32_t s, F&& f) {
    if (s == virtualStart()) {
      for (const auto& e : start_edges_) {
        pending_speed_ = e.v_end;
        f(e.target, e.duration);
      }
      return;
    }
    if (skip_) return;
    const std::uint32_t l = lattice(s);
    const int k = frame_.heading(l);
    const int lx = frame_.lx(l);
    const int ly = frame_.ly(l);
    const int a = adaptation(s);
    const float v_in = nodes_.get(s);
    // min_duration bounds edges entered at up to max_speed.
    const bool may_skip = v_in <= max_speed_;
    const CellIndex c = frame_.cell(l);
    const bool in_margin = std::find(in_margin_.begin(), in_margin_.end(), s) != in_margin_.end();
    const CostMap& map = data_.map();
    const std::uint8_t* cells = map.cells().data() + static_cast<std::ptrdiff_t>(map.index(c.i, c.j));
    const auto w = static_cast<std::ptrdiff_t>(map.width());
    const auto& prims = library_.controls().forHeading(k);
    for (std::size_t p = 0; p < prims.size(); ++p) {
      const int nx = lx + prims[p].dx;
      const int ny = ly + prims[p].dy;
      if (!frame_.contains(nx, ny)) continue;
      const std::uint32_t tl = frame_.id(nx, ny, prims[p].end_heading);
      const CellIndex tc = frame_.cell(tl);
      candidates_.clear();
      for (int b = 0; b < static_cast<int>(n_adapt_); ++b) {
        const AdaptedEdge& e = library_.edge(k, p, a, b);
        if (!e.feasible) continue;
        const CellIndex o = library_.adaptations().offset(prims[p].end_heading, b);
        const double h = heuristic_.at(tc.i + o.i, tc.j + o.j);
        if (std::isfinite(h)) candidates_.push_back({static_cast<double>(e.motion.free_cost) + h, b});
      }
      std::sort(candidates_.begin(), candidates_.end());
      // The best adaptation among those whose edge is clear and could still lower the
      // successor's g (an edge that cannot is neither checked nor timed).
      for (const auto& [score, b] : candidates_) {
        const AdaptedEdge& e = library_.edge(k, p, a, b);
        if (may_skip && !f.improves(id(tl, b), static_cast<double>(e.min_duration))) continue;
        const Motion& m = e.motion;
        if (in_margin ? leavingMarginBlocked(m, c) : data_.motionBlocked(m, c.i, c.j)) continue;
        const Timing timing = timeMotion(m, cells, w, data_, v_in, accel_, decel_, speeds_, steps_);
        if (std::isfinite(timing.duration)) {
          pending_speed_ = timing.v_end;
          f(id(tl, b), timing.duration);
        }
        break;
      }
    }
  }

 private:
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
  const EdgeLibrary& library_;
  TimeHeuristic& heuristic_;
  NodeScratch& nodes_;
  const std::vector<StartEdge>& start_edges_;
  std::vector<std::uint32_t> in_margin_;  ///< targets of start edges that end inside the padding
  std::uint32_t n_adapt_;
  GoalRegion goal_;
  float accel_;
  float decel_;
  float max_speed_;
  float pending_speed_ = 0.0F;
  bool skip_ = false;
  std::vector<std::pair<double, int>> candidates_;
  std::vector<float> speeds_;
  std::vector<float> steps_;
};

class KeaslContext final : public LatticeContextBase<EdgeLibrary> {
 public:
  explicit KeaslContext(std::shared_ptr<const SharedKeasl> shared)
      : LatticeContextBase("keasl", shared->robot, shared->settings.lattice, shared->libraries),
        shared_(std::move(shared)) {}

  Status plan(const PlanRequest& request, const StopCondition& stop, PlanResult& result) override {
    return guard(planName().c_str(), [&] { return planImpl(request, stop, result); });
  }

 private:
  /// Online edges from the robot's exact pose to the successors of the lattice points `sources`,
  /// each to the adaptation that minimises free-ground duration + heuristic among the clear ones,
  /// the fastest kept where two reach the same state.
  void buildStartEdges(const LatticeFrame& frame, const LatticeMapData& data, const RobotState& start,
                       int start_heading, const std::vector<CellIndex>& sources) {
    start_edges_.clear();
    std::unordered_map<std::uint32_t, std::size_t> by_target;  // the fastest edge to each state
    for (const CellIndex& source : sources)
      addStartEdges(frame, data, start, start_heading, source, by_target);
  }

  /// The online edges along the primitives of lattice point `start_cell` (the robot's pose taken
  /// relative to it), each kept unless a faster one reaches the same state.
  void addStartEdges(const LatticeFrame& frame, const LatticeMapData& data, const RobotState& start,
                     int start_heading, CellIndex start_cell,
                     std::unordered_map<std::uint32_t, std::size_t>& by_target) {
    const CostMap& map = data.map();
    const EdgeLibrary& lib = *tables_;
    const Vec2 origin = map.cellCenter(start_cell.i, start_cell.j);
    const Pose2 from{start.pose.x - origin.x(), start.pose.y - origin.y(), start.pose.yaw};
    const double spacing = lib.controls().options().lattice_spacing;
    const double r = map.resolution();
    const RobotModel& robot = shared_->robot;
    const int lx = (start_cell.i - frame.origin_i) / frame.step;
    const int ly = (start_cell.j - frame.origin_j) / frame.step;
    std::vector<float> speeds;
    std::vector<float> steps;
    for (const auto& prim : lib.controls().forHeading(start_heading)) {
      const int nx = lx + prim.dx;
      const int ny = ly + prim.dy;
      if (!frame.contains(nx, ny)) continue;
      const CellIndex tc = frame.cell(frame.id(nx, ny, prim.end_heading));
      std::vector<std::pair<double, int>> order;
      for (int b = 0; b < lib.adaptations().size(); ++b) {
        const CellIndex o = lib.adaptations().offset(prim.end_heading, b);
        const double h = heuristic_.at(tc.i + o.i, tc.j + o.j);
        if (std::isfinite(h)) order.push_back({h, b});
      }
      std::sort(order.begin(), order.end());
      const int zero = lib.adaptations().zero();
      bool best_done = false;
      for (const auto& [h, b] : order) {
        if (best_done && b != zero) continue;
        const CellIndex o = lib.adaptations().offset(prim.end_heading, b);
        const Pose2 to{prim.dx * spacing + o.i * r, prim.dy * spacing + o.j * r,
                       HeadingSet::angle(prim.end_heading)};
        double length = 0.0;
        auto poses = connect(from, to, robot.maxCurvature(), r, &length);
        if (poses.empty()) continue;
        bool clear = true;
        MarginExit margin(data.checker());
        for (auto& p : poses) {
          p.pose.x += origin.x();
          p.pose.y += origin.y();
          clear = clear && !margin.blocked(p.pose);
        }
        if (!clear) continue;
        // Time it with the same forward / backward pass as library edges.
        Motion m;
        for (std::size_t i = 1; i < poses.size(); ++i) {
          const CellIndex cc = map.worldToCell(poses[i].pose.x, poses[i].pose.y);
          m.samples.push_back({static_cast<std::int16_t>(cc.i - start_cell.i),
                               static_cast<std::int16_t>(cc.j - start_cell.j),
                               static_cast<float>(length / static_cast<double>(poses.size() - 1)),
                               static_cast<float>(1.0 / robot.curvatureSpeedCap(poses[i].kappa)),
                               static_cast<float>(robot.curvatureSpeedCap(poses[i].kappa))});
        }
        const std::uint8_t* cells =
            map.cells().data() + static_cast<std::ptrdiff_t>(map.index(start_cell.i, start_cell.j));
        const Timing timing = timeMotion(m, cells, map.width(), data, static_cast<float>(start.speed),
                                         static_cast<float>(robot.max_accel),
                                         static_cast<float>(robot.max_decel), speeds, steps);
        if (!std::isfinite(timing.duration)) continue;
        const std::uint32_t target =
            frame.id(nx, ny, prim.end_heading) * static_cast<std::uint32_t>(lib.adaptations().size()) +
            static_cast<std::uint32_t>(b);
        const bool ends_in_margin = data.checker().inCollision(poses.back().pose);
        StartEdge edge{target, timing.duration, timing.v_end, std::move(poses), ends_in_margin};
        if (const auto it = by_target.find(target); it == by_target.end()) {
          by_target.emplace(target, start_edges_.size());
          start_edges_.push_back(std::move(edge));
        } else if (edge.duration < start_edges_[it->second].duration) {
          start_edges_[it->second] = std::move(edge);
        }
        if (b == zero) break;
        best_done = true;
      }
    }
  }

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
    const std::vector<CellIndex> sources = startSources(frame, start_cell, start_node);
    if (auto st = resetHeuristic(request, result); !st.ok()) return st;
    nodes_.prepare(KeaslGraph::stateCount(frame, lib), frame.numStates());
    buildStartEdges(frame, data(), request.start, start_heading, sources);
    // Without any online start edge (a pose the spirals cannot leave), start from the lattice state.
    const bool exact_start =
        !start_edges_.empty() ||
        data().footprintBlocked(lib.startFootprint(start_heading), start_node.i, start_node.j);
    KeaslGraph graph(frame, data(), lib, heuristic_, nodes_, start_edges_,
                     shared_->settings.lattice.goalRegion(request.goal), shared_->robot);
    const std::uint32_t virtual_start = graph.virtualStart();
    std::uint32_t start = virtual_start;
    if (!exact_start) {
      start = graph.id(lattice_start, lib.adaptations().zero());
      nodes_.set(start, static_cast<float>(request.start.speed));
    }
    const auto assemble = [&](const std::vector<std::uint32_t>& states) {
      return this->assemble(graph, frame, map, states);
    };
    const auto position = [&](std::uint32_t s) -> std::optional<Vec2> {
      if (s == virtual_start) return std::nullopt;
      return worldOf(graph, map, s);
    };
    return searchAndAccept(graph, start, request, caller_stop, assemble, position, result);
  }

  [[nodiscard]] static Vec2 worldOf(const KeaslGraph& graph, const CostMap& map, std::uint32_t s) {
    const CellIndex c = graph.adaptedCell(s);
    return map.cellCenter(c.i, c.j);
  }

  /// The adapted path's poses in world coordinates, with arc length and curvature.
  Trajectory assemble(const KeaslGraph& graph, const LatticeFrame& frame, const CostMap& map,
                      const std::vector<std::uint32_t>& states) const {
    const EdgeLibrary& lib = *tables_;
    Trajectory traj;
    double s0 = 0.0;
    auto append = [&](const std::vector<Primitive::Sample>& poses, const Vec2& at) {
      for (std::size_t p = traj.points.empty() ? 0 : 1; p < poses.size(); ++p) {
        TrajectoryPoint q;
        q.x = at.x() + poses[p].pose.x;
        q.y = at.y() + poses[p].pose.y;
        q.yaw = poses[p].pose.yaw;
        q.kappa = poses[p].kappa;
        q.s = s0 + poses[p].s;
        traj.points.push_back(q);
      }
      s0 = traj.points.back().s;
    };
    for (std::size_t k = 0; k + 1 < states.size(); ++k) {
      const std::uint32_t from = states[k];
      const std::uint32_t to = states[k + 1];
      if (from == graph.virtualStart()) {
        for (const auto& e : start_edges_) {
          if (e.target == to) {
            append(e.poses, Vec2::Zero());
            break;
          }
        }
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
        append(e.motion.poses, map.cellCenter(c.i, c.j));
        break;
      }
    }
    if (traj.points.empty() && !states.empty() && states.front() != graph.virtualStart()) {
      TrajectoryPoint q;
      const Vec2 c = worldOf(graph, map, states.front());
      q.x = c.x();
      q.y = c.y();
      q.yaw = HeadingSet::angle(frame.heading(graph.lattice(states.front())));
      traj.points.push_back(q);
    }
    return traj;
  }

  std::shared_ptr<const SharedKeasl> shared_;
  NodeScratch nodes_;
  std::vector<StartEdge> start_edges_;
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
      shared->settings.lattice = parseLatticeSettings(values, robot.min_turning_radius);
      shared->settings.world_anchor = values.getString("lattice_anchor") == "world";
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

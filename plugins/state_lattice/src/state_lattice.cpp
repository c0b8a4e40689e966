// The plain state lattice search space: (x, y, heading) lattice states, a control set of cubic
// spirals generated from the robot model, edge cost = duration at the speed caps, the 2D time
// heuristic, ARA*. The paper's "standard state lattice" baseline.

#include "tseasl/core/lattice_search.hpp"
#include "tseasl/core/terrain.hpp"
#include "tseasl/plugin/export.hpp"
#include "tseasl/plugin/lattice_parameters.hpp"
#include "tseasl/plugin/lattice_support.hpp"

#include <algorithm>
#include <sstream>

namespace tseasl::plugins {
namespace {

using namespace tseasl::plugin;

/// What every context of one configured search space shares, read-only (the motion tables are
/// built once per map resolution, under a lock, and never change afterwards).
struct SharedLattice {
  RobotModel robot;
  LatticeSettings settings;
  /// The slope cost layer on maps with elevation (withSlopeCost): off when lethal_slope is 0.
  double free_slope = 0.0;
  double lethal_slope = 0.0;
  ControlSet controls;
  PerResolution<MotionTable> tables{
      [this](double resolution) { return std::make_shared<const MotionTable>(controls, robot, resolution); }};
};

class StateLatticeContext final : public LatticeContextBase<MotionTable> {
 public:
  explicit StateLatticeContext(std::shared_ptr<const SharedLattice> shared)
      : LatticeContextBase("state_lattice", shared->robot, shared->settings, shared->tables),
        shared_(std::move(shared)) {}

  Status plan(const PlanRequest& request, const StopCondition& stop, PlanResult& result) override {
    return guard(planName().c_str(), [&] { return planImpl(request, stop, result); });
  }

 protected:
  /// A 2D planner's view of the ground: the steepest slope near each cell as traversal cost,
  /// lethal beyond slope_lethal_deg (the map itself without elevation or with slope_cost off).
  std::shared_ptr<const CostMap> planningMap(const std::shared_ptr<const CostMap>& map) override {
    if (!map->hasElevation() || !(shared_->lethal_slope > 0.0)) return map;
    return std::make_shared<const CostMap>(
        withSlopeCost(*map, shared_->robot, shared_->free_slope, shared_->lethal_slope));
  }

 private:
  Status planImpl(const PlanRequest& request, const StopCondition& caller_stop, PlanResult& result) {
    if (auto st = beginPlan(request, result); !st.ok()) return st;
    const CostMap& map = *request.map;
    const CellIndex start_cell = map.worldToCell(request.start.pose.x, request.start.pose.y);
    const int start_heading = HeadingSet::nearest(request.start.pose.yaw);
    // The plan starts at the lattice state the robot's pose snaps to: its footprint must be free.
    if (data().footprintBlocked(tables_->startFootprint(start_heading), start_cell.i, start_cell.j)) {
      return invalidArgument("plan: start " + describePose(request.start.pose) + " is in collision");
    }
    const MotionTable& motions = *tables_;
    const LatticeFrame frame = LatticeFrame::anchoredAt(map, motions.cellsPerLatticeStep(), start_cell);
    if (auto st = resetHeuristic(request, result, caller_stop); !st.ok()) return st;
    PlainLatticeGraph graph(frame, data(), motions, heuristic_, shared_->settings.goalRegion(request.goal),
                            request.motions);
    const std::uint32_t start = frame.id((start_cell.i - frame.origin_i) / frame.step,
                                         (start_cell.j - frame.origin_j) / frame.step, start_heading);
    // A moving robot's first motion goes on the way it moves.
    constexpr double kMoving = 0.05;
    const double v = request.start.speed;
    if (std::abs(v) > kMoving) graph.restrictStart(start, {v < 0.0, false}, v > 0.0);
    const auto assemble = [&](const std::vector<std::uint32_t>& states) {
      return assembleLatticePath(map, frame, motions, states, motionsAlong(frame, motions, states));
    };
    const auto position = [&](std::uint32_t s) -> std::optional<Vec2> {
      const CellIndex c = frame.cell(s);
      return map.cellCenter(c.i, c.j);
    };
    return searchAndAccept(graph, start, request, assemble, position, result);
  }

  std::shared_ptr<const SharedLattice> shared_;
};

class StateLattice final : public SearchSpace {
 public:
  [[nodiscard]] std::string typeName() const override { return "state_lattice"; }

  [[nodiscard]] std::vector<ParameterDescription> describeParameters() const override {
    using T = ParameterType;
    auto params = latticeParameterDescriptions();
    params.push_back(
        {"slope_cost",
         T::kBool,
         true,
         "on maps with elevation, add a heading-independent slope cost: the steepest slope within "
         "the footprint's circumscribed radius of a cell, free up to slope_free_deg, rising to "
         "the highest traversal cost at slope_lethal_deg and lethal beyond",
         {},
         {},
         {}});
    params.push_back(
        {"slope_free_deg", T::kDouble, 5.0, "slopes up to this cost nothing (degrees)", 0.0, 89.0, {}});
    params.push_back(
        {"slope_lethal_deg",
         T::kDouble,
         0.0,
         "slopes beyond this are lethal (degrees); 0 takes the robot's min(max_roll, max_pitch), "
         "the steepest slope it may cross at any heading",
         0.0,
         89.0,
         {}});
    return params;
  }

  Status configure(const RobotModel& robot, const ParameterMap& parameters) override {
    return guard("state_lattice.configure", [&] {
      if (shared_) return failedPrecondition("state_lattice is already configured");
      std::optional<ResolvedParameters> values;
      if (auto st = validateConfiguration(robot, describeParameters(), parameters, values); !st.ok())
        return st;
      auto shared = std::make_shared<SharedLattice>();
      shared->robot = robot;
      shared->settings = parseLatticeSettings(*values, robot);
      if (values->getBool("slope_cost")) {
        const double lethal = values->getDouble("slope_lethal_deg");
        shared->lethal_slope =
            lethal > 0.0 ? fromDegrees(lethal) : std::min(robot.terrain.max_roll, robot.terrain.max_pitch);
        shared->free_slope = fromDegrees(values->getDouble("slope_free_deg"));
        if (!(shared->free_slope < shared->lethal_slope)) {
          return invalidArgument(
              "slope_free_deg must be below slope_lethal_deg (or the robot's attitude limit)");
        }
      }
      shared->controls = ControlSet::generate(shared->settings.controls);
      if (auto st = checkPrecomputeResolution(shared->settings); !st.ok()) return st;
      if (const double r = shared->settings.precompute_resolution; r > 0.0) (void)shared->tables.get(r);
      shared_ = std::move(shared);
      return Status::success();
    });
  }

  Status createContext(std::unique_ptr<SearchContext>& context) const override {
    return guard("state_lattice.createContext", [&] {
      if (!shared_) return failedPrecondition("state_lattice: configure() was not called");
      context = std::make_unique<StateLatticeContext>(shared_);
      return Status::success();
    });
  }

 private:
  std::shared_ptr<const SharedLattice> shared_;
};

}  // namespace
}  // namespace tseasl::plugins

TSEASL_EXPORT_SEARCH_SPACE(tseasl::plugins::StateLattice, "state_lattice",
                           "Plain (x, y, heading) state lattice with time-optimal ARA* search")

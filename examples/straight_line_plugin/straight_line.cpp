// straight_line: a minimal search space for the SDK's example. It drives straight at the goal
// when the robot can (the straight segment is collision-free and the turn at the start is
// feasible), timed with the SDK's velocity profile; otherwise it reports that there is no path.
#include "tseasl/core/evaluation.hpp"
#include "tseasl/plugin/export.hpp"

#include <cmath>

namespace {
using namespace tseasl;
using namespace tseasl::plugin;

class StraightLineContext final : public SearchContext {
 public:
  explicit StraightLineContext(RobotModel robot) : robot_(std::move(robot)) {}

  Status plan(const PlanRequest& request, const StopCondition&, PlanResult& result) override {
    return guard("straight_line.plan", [&] {
      if (!request.map) return invalidArgument("plan: no map");
      result = {};
      const Pose2 a = request.start.pose;
      const Pose2 b = request.goal;
      const double yaw = std::atan2(b.y - a.y, b.x - a.x);
      const double length = std::hypot(b.x - a.x, b.y - a.y);
      std::vector<Pose2> poses;
      const int n = std::max(2, static_cast<int>(std::ceil(length / 0.1)) + 1);
      for (int i = 0; i < n; ++i) {
        const double f = static_cast<double>(i) / (n - 1);
        poses.push_back({a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), yaw});
      }
      PathEvaluation eval;
      if (auto st = evaluate({request.map, Trajectory::fromPoses(poses), request.start.speed}, eval);
          !st.ok()) {
        return st;
      }
      const bool heading_ok = std::abs(std::remainder(yaw - a.yaw, 2.0 * M_PI)) < 0.1;
      if (!eval.collision_free || !heading_ok || !std::isfinite(eval.duration)) {
        result.no_path = true;
        return Status::success();
      }
      result.found = true;
      result.trajectory = eval.trajectory;
      result.cost = eval.duration;
      result.final_eps = 1.0;
      result.solutions.push_back({1.0, eval.duration, 0, 0.0});
      return Status::success();
    });
  }
  Status evaluate(const EvaluateRequest& request, PathEvaluation& result) override {
    return guard("straight_line.evaluate", [&] {
      if (!request.map) return invalidArgument("evaluate: no map");
      const CollisionChecker checker(request.map, robot_, UnknownCellPolicy{});
      result = evaluatePath(request.path, request.start_speed, checker);
      return Status::success();
    });
  }
  Status repair(const RepairRequest&, const StopCondition&, PlanResult&) override {
    return {StatusCode::kUnimplemented, "straight_line cannot repair"};
  }
  void reset() override {}

 private:
  RobotModel robot_;
};

class StraightLine final : public SearchSpace {
 public:
  [[nodiscard]] std::string typeName() const override { return "straight_line"; }
  [[nodiscard]] std::vector<ParameterDescription> describeParameters() const override { return {}; }
  Status configure(const RobotModel& robot, const ParameterMap& parameters) override {
    return guard("straight_line.configure", [&] {
      if (auto st = validateParameters(describeParameters(), parameters); !st.ok()) return st;
      robot_ = robot;
      configured_ = true;
      return Status::success();
    });
  }
  Status createContext(std::unique_ptr<SearchContext>& context) const override {
    if (!configured_) return failedPrecondition("straight_line: configure() was not called");
    context = std::make_unique<StraightLineContext>(robot_);
    return Status::success();
  }

 private:
  RobotModel robot_;
  bool configured_ = false;
};
}  // namespace

TSEASL_EXPORT_SEARCH_SPACE(StraightLine, "straight_line", "Straight at the goal when possible (SDK example)")

#include "tseasl/plugin/lattice_support.hpp"

#include <sstream>

namespace tseasl::plugin {

std::string describePose(const Pose2& p) {
  std::ostringstream out;
  out << "(" << p.x << ", " << p.y << ", " << p.yaw << ")";
  return out.str();
}

Status checkPlanRequest(const PlanRequest& request, const std::string& operation) {
  if (!request.map) return invalidArgument(operation + ": no map");
  if (!isFinite(request.start.pose) || !std::isfinite(request.start.speed)) {
    return invalidArgument(operation + ": start is not finite");
  }
  if (!isFinite(request.goal)) return invalidArgument(operation + ": goal is not finite");
  if (!request.map->containsWorld(request.start.pose.x, request.start.pose.y)) {
    return invalidArgument(operation + ": start " + describePose(request.start.pose) + " is off the map");
  }
  if (!request.map->containsWorld(request.goal.x, request.goal.y)) {
    return invalidArgument(operation + ": goal " + describePose(request.goal) + " is off the map");
  }
  return Status::success();
}

}  // namespace tseasl::plugin

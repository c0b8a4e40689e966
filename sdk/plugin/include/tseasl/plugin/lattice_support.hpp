#pragma once
// Checks every lattice search space makes of a plan request before searching.

#include "tseasl/plugin/search_space.hpp"

#include <string>

namespace tseasl::plugin {

/// "(x, y, yaw)".
[[nodiscard]] std::string describePose(const Pose2& pose);

/// INVALID_ARGUMENT naming the problem when the request has no map, a start or goal that is not
/// finite, or a start or goal off the map; OK otherwise. `operation` prefixes the message.
[[nodiscard]] Status checkPlanRequest(const PlanRequest& request, const std::string& operation);

}  // namespace tseasl::plugin

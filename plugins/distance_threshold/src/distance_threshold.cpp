// TSEASL with the paper's distance threshold: when the robot is farther than distance_threshold
// from t_prev it can no longer rejoin it, so t_now is published even if not sufficiently cheaper.
#include "tseasl/plugin/cycle_arbiter.hpp"
#include "tseasl/plugin/export.hpp"

namespace {
struct DistanceThresholdTraits {
  static constexpr const char* kTypeName = "distance_threshold";
  static std::vector<tseasl::plugin::ParameterDescription> descriptions() {
    return tseasl::plugin::distanceThresholdParameterDescriptions();
  }
  static void adjust(tseasl::plugin::ArbitrationOptions&) {}
};
using DistanceThreshold = tseasl::plugin::CycleArbiter<DistanceThresholdTraits>;
}  // namespace

TSEASL_EXPORT_ARBITER(DistanceThreshold, DistanceThresholdTraits::kTypeName,
                      "TSEASL alpha-selector plus a distance threshold beyond which t_now is published")

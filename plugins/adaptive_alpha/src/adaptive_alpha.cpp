// TSEASL with alpha chosen each cycle from the surroundings (the paper's future work): near 1 in
// the open, where flipping around obstacles is no danger, lower in clutter, where stability matters.
#include "tseasl/plugin/cycle_arbiter.hpp"
#include "tseasl/plugin/export.hpp"

namespace {
struct AdaptiveAlphaTraits {
  static constexpr const char* kTypeName = "adaptive_alpha";
  static std::vector<tseasl::plugin::ParameterDescription> descriptions() {
    return tseasl::plugin::adaptiveAlphaParameterDescriptions();
  }
  static void adjust(tseasl::plugin::ArbitrationOptions& o) { o.adaptive.enabled = true; }
};
using AdaptiveAlpha = tseasl::plugin::CycleArbiter<AdaptiveAlphaTraits>;
}  // namespace

TSEASL_EXPORT_ARBITER(AdaptiveAlpha, AdaptiveAlphaTraits::kTypeName,
                      "TSEASL with alpha from obstacle density near the robot and along t_prev'")

// The baseline arbiter: always publishes t_now (KEASL alone, as the paper's baseline), and still
// reports the MHD of what it publishes to what it published before.
#include "tseasl/plugin/cycle_arbiter.hpp"
#include "tseasl/plugin/export.hpp"

#include <algorithm>

namespace {
struct PassthroughTraits {
  static constexpr const char* kTypeName = "passthrough";
  static std::vector<tseasl::plugin::ParameterDescription> descriptions() {
    // Only the MHD's sampling: nothing is compared or repaired.
    auto d = tseasl::plugin::alphaParameterDescriptions();
    d.erase(std::remove_if(d.begin(), d.end(), [](const auto& p) { return p.name != "mhd_sample_step"; }),
            d.end());
    return d;
  }
  static void adjust(tseasl::plugin::ArbitrationOptions& o) { o.always_publish_new = true; }
};
using Passthrough = tseasl::plugin::CycleArbiter<PassthroughTraits>;
}  // namespace

TSEASL_EXPORT_ARBITER(Passthrough, PassthroughTraits::kTypeName,
                      "Baseline: always publishes the new plan t_now")

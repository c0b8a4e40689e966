// The baseline arbiter: always publishes t_now (KEASL alone, as the paper's baseline), and still
// reports the MHD of what it publishes to what it published before.
#include "tseasl/plugin/cycle_arbiter.hpp"
#include "tseasl/plugin/export.hpp"

namespace {
struct PassthroughTraits {
  static constexpr const char* kTypeName = "passthrough";
  static std::vector<tseasl::plugin::ParameterDescription> descriptions() {
    auto d = tseasl::plugin::alphaParameterDescriptions();
    d.erase(d.begin());  // no alpha: nothing is compared
    return d;
  }
  static void adjust(tseasl::plugin::ArbitrationOptions& o) { o.always_publish_new = true; }
};
using Passthrough = tseasl::plugin::CycleArbiter<PassthroughTraits>;
}  // namespace

TSEASL_EXPORT_ARBITER(Passthrough, PassthroughTraits::kTypeName,
                      "Baseline: always publishes the new plan t_now")

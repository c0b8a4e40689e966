// The TSEASL alpha-selector: publishes t_now only when it is cheaper than alpha times the updated
// previous trajectory t_prev'.
#include "tseasl/plugin/cycle_arbiter.hpp"
#include "tseasl/plugin/export.hpp"

namespace {
struct TseaslAlphaTraits {
  static constexpr const char* kTypeName = "tseasl_alpha";
  static std::vector<tseasl::plugin::ParameterDescription> descriptions() {
    return tseasl::plugin::alphaParameterDescriptions();
  }
  static void adjust(tseasl::plugin::ArbitrationOptions&) {}
};
using TseaslAlpha = tseasl::plugin::CycleArbiter<TseaslAlphaTraits>;
}  // namespace

TSEASL_EXPORT_ARBITER(TseaslAlpha, TseaslAlphaTraits::kTypeName,
                      "TSEASL: keep the updated previous trajectory unless t_now < alpha * cost(t_prev')")

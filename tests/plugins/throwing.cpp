// A search space whose methods throw: guard() must turn that into INTERNAL statuses.
#include "tseasl/plugin/export.hpp"

#include <stdexcept>

namespace {
using namespace tseasl::plugin;
class ThrowingContext final : public SearchContext {
 public:
  Status plan(const PlanRequest&, const tseasl::StopCondition&, PlanResult&) override {
    return guard("throwing.plan", []() -> Status { throw std::runtime_error("boom in plan"); });
  }
  Status evaluate(const EvaluateRequest&, tseasl::PathEvaluation&) override {
    return guard("throwing.evaluate", []() -> Status { throw 42; });
  }
  Status repair(const RepairRequest&, const tseasl::StopCondition&, PlanResult&) override {
    return guard("throwing.repair", []() -> Status { throw std::logic_error("boom in repair"); });
  }
  void reset() override {}
};
class Throwing final : public SearchSpace {
 public:
  [[nodiscard]] std::string typeName() const override { return "throwing"; }
  [[nodiscard]] std::vector<ParameterDescription> describeParameters() const override { return {}; }
  Status configure(const tseasl::RobotModel&, const ParameterMap&) override { return Status::success(); }
  Status createContext(std::unique_ptr<SearchContext>& context) const override {
    context = std::make_unique<ThrowingContext>();
    return Status::success();
  }
};
}  // namespace
TSEASL_EXPORT_SEARCH_SPACE(Throwing, "throwing", "Throws from every entry point (test)")

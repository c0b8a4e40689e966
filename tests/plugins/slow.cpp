// A search space that ignores its stop condition and sleeps `sleep_ms` in every plan (test of
// deadline overruns and of draining with a cycle running). It never finds a path.
#include "tseasl/plugin/export.hpp"

#include <chrono>
#include <thread>

namespace {
using namespace tseasl::plugin;
class SlowContext final : public SearchContext {
 public:
  explicit SlowContext(double sleep_ms) : sleep_ms_(sleep_ms) {}
  Status plan(const PlanRequest&, const tseasl::StopCondition&, PlanResult& result) override {
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(sleep_ms_));
    result = {};
    result.no_path = true;
    result.planning_ms = sleep_ms_;
    return Status::success();
  }
  Status evaluate(const EvaluateRequest&, tseasl::PathEvaluation&) override {
    return {StatusCode::kUnimplemented, "slow: no evaluate"};
  }
  Status repair(const RepairRequest&, const tseasl::StopCondition&, PlanResult&) override {
    return {StatusCode::kUnimplemented, "slow: no repair"};
  }
  void reset() override {}

 private:
  double sleep_ms_;
};
class Slow final : public SearchSpace {
 public:
  [[nodiscard]] std::string typeName() const override { return "slow"; }
  [[nodiscard]] std::vector<ParameterDescription> describeParameters() const override {
    return {{"sleep_ms", ParameterType::kDouble, 500.0, "how long every plan sleeps, ms", 0.0, 60000.0, {}}};
  }
  Status configure(const tseasl::RobotModel&, const ParameterMap& parameters) override {
    return guard("slow.configure", [&] {
      const auto d = describeParameters();
      if (auto st = validateParameters(d, parameters); !st.ok()) return st;
      sleep_ms_ = ResolvedParameters(d, parameters).getDouble("sleep_ms");
      return Status::success();
    });
  }
  Status createContext(std::unique_ptr<SearchContext>& context) const override {
    context = std::make_unique<SlowContext>(sleep_ms_);
    return Status::success();
  }

 private:
  double sleep_ms_ = 500.0;
};
}  // namespace
TSEASL_EXPORT_SEARCH_SPACE(Slow, "slow", "Sleeps in every plan, ignoring the stop condition (test)")

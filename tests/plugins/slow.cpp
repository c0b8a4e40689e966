// A search space that sleeps `sleep_ms` in every plan, ignoring its stop condition (test of
// deadline overruns and of draining with a cycle running) unless `honour_stop` (then it stops
// when cancelled or at its deadline, as a real search does: test of cancellation). It never
// finds a path.
#include "tseasl/plugin/export.hpp"

#include <chrono>
#include <thread>

namespace {
using namespace tseasl::plugin;
class SlowContext final : public SearchContext {
 public:
  SlowContext(double sleep_ms, bool honour_stop) : sleep_ms_(sleep_ms), honour_stop_(honour_stop) {}
  Status plan(const PlanRequest&, const tseasl::StopCondition& stop, PlanResult& result) override {
    result = {};
    const auto t0 = std::chrono::steady_clock::now();
    const auto until = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double, std::milli>(sleep_ms_));
    if (!honour_stop_) {
      std::this_thread::sleep_until(until);
      result.no_path = true;
    } else {
      while (std::chrono::steady_clock::now() < until) {
        if (const auto why = stop.check(0, true); why != tseasl::StopReason::kNone) {
          result.stop = why;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      result.no_path = result.stop == tseasl::StopReason::kNone;
    }
    result.planning_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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
  bool honour_stop_;
};
class Slow final : public SearchSpace {
 public:
  [[nodiscard]] std::string typeName() const override { return "slow"; }
  [[nodiscard]] std::vector<ParameterDescription> describeParameters() const override {
    return {
        {"sleep_ms", ParameterType::kDouble, 500.0, "how long every plan sleeps, ms", 0.0, 60000.0, {}},
        {"honour_stop", ParameterType::kBool, false, "stop when cancelled or at the deadline", {}, {}, {}}};
  }
  Status configure(const tseasl::RobotModel&, const ParameterMap& parameters) override {
    return guard("slow.configure", [&] {
      const auto d = describeParameters();
      if (auto st = validateParameters(d, parameters); !st.ok()) return st;
      const ResolvedParameters values(d, parameters);
      sleep_ms_ = values.getDouble("sleep_ms");
      honour_stop_ = values.getBool("honour_stop");
      return Status::success();
    });
  }
  Status createContext(std::unique_ptr<SearchContext>& context) const override {
    context = std::make_unique<SlowContext>(sleep_ms_, honour_stop_);
    return Status::success();
  }

 private:
  double sleep_ms_ = 500.0;
  bool honour_stop_ = false;
};
}  // namespace
TSEASL_EXPORT_SEARCH_SPACE(Slow, "slow", "Sleeps in every plan, ignoring the stop condition (test)")

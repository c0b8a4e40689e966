#pragma once
// An Arbiter built on ArbitrationCycle: a plugin supplies its type name, its parameter
// descriptions and how its options differ, and exports CycleArbiter<Traits>.
//
//   struct MyTraits {
//     static constexpr const char* kTypeName = "my_arbiter";
//     static std::vector<ParameterDescription> descriptions();
//     static void adjust(ArbitrationOptions& options);
//   };
//   using MyArbiter = tseasl::plugin::CycleArbiter<MyTraits>;
//   TSEASL_EXPORT_ARBITER(MyArbiter, MyTraits::kTypeName, "what it does")

#include "tseasl/plugin/arbitration.hpp"

#include <memory>

namespace tseasl::plugin {

template <class Traits>
class CycleArbiter final : public Arbiter {
 public:
  [[nodiscard]] std::string typeName() const override { return Traits::kTypeName; }
  [[nodiscard]] std::vector<ParameterDescription> describeParameters() const override {
    return Traits::descriptions();
  }

  Status configure(const ParameterMap& parameters) override {
    return guard(Traits::kTypeName, [&] {
      if (options_) return failedPrecondition(std::string(Traits::kTypeName) + " is already configured");
      const auto descriptions = describeParameters();
      if (auto st = validateParameters(descriptions, parameters); !st.ok()) return st;
      ArbitrationOptions options = parseArbitrationOptions(ResolvedParameters(descriptions, parameters));
      Traits::adjust(options);
      if (options.adaptive.enabled && options.adaptive.alpha_clutter > options.adaptive.alpha_open) {
        return invalidArgument("alpha_clutter must not exceed alpha_open");
      }
      options_ = std::make_shared<const ArbitrationOptions>(options);
      return Status::success();
    });
  }

  Status createContext(std::unique_ptr<ArbiterContext>& context) const override {
    return guard(Traits::kTypeName, [&] {
      if (!options_)
        return failedPrecondition(std::string(Traits::kTypeName) + ": configure() was not called");
      context = std::make_unique<Context>(options_);
      return Status::success();
    });
  }

 private:
  class Context final : public ArbiterContext {
   public:
    explicit Context(std::shared_ptr<const ArbitrationOptions> options) : options_(std::move(options)) {}
    Status runCycle(const CycleInput& input, SearchContext& search, const StopCondition& stop,
                    CycleResult& result) override {
      return guard(Traits::kTypeName, [&] {
        if (!input.map) return invalidArgument("cycle: no map");
        return cycle_.run(input, search, stop, *options_, result);
      });
    }
    void reset() override { cycle_.reset(); }
    Status resume(const Trajectory& previous, std::uint64_t goal_id) override {
      return guard(Traits::kTypeName, [&] {
        if (previous.size() < 2) return invalidArgument("resume: a trajectory needs two points");
        cycle_.resume(previous, goal_id);
        return Status::success();
      });
    }

   private:
    std::shared_ptr<const ArbitrationOptions> options_;
    ArbitrationCycle cycle_;
  };

  std::shared_ptr<const ArbitrationOptions> options_;
};

}  // namespace tseasl::plugin

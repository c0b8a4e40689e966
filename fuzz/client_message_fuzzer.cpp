// libFuzzer harness: bytes from a client through what the server does with them. The input is a
// serialized tseasl.v1.ClientMessage; it is parsed, then applied to a session that already has a
// small map, state and goal (so patches, states and cycle requests reach their checks), and a
// cycle request (or a hello with a resume record) is prepared and run with a small expansion cap. Nothing may
// crash, leak or hit undefined behaviour; errors are expected and are the server's answers.
#include "session.hpp"

#include "tseasl/api/convert.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/host/config.hpp"
#include "tseasl/host/registry.hpp"

#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace {

using namespace tseasl;

std::shared_ptr<host::Registry> g_registry;
v1::ClientMessage g_map, g_state, g_goal;

constexpr const char* kConfig = R"(
robots:
  warthog: {}
search_spaces:
  lattice: {plugin: state_lattice, time_budget_ms: 50}
  keasl: {plugin: keasl, time_budget_ms: 50}
arbiters:
  tseasl: {plugin: tseasl_alpha}
profiles:
  default: {search_space: lattice, arbiter: tseasl, robot: warthog}
  keasl: {search_space: keasl, arbiter: tseasl, robot: warthog}
)";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  std::vector<std::string> errors;
  const host::Config config = host::parseConfig(YAML::Load(kConfig), ".", errors);
  g_registry = host::Registry::build(config, {TSEASL_FUZZ_PLUGIN_DIR}, errors);
  if (!errors.empty() || g_registry->profile("default") == nullptr) {
    for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
    std::abort();
  }
  ForestOptions o;
  o.width_m = 8.0;
  o.height_m = 8.0;
  o.resolution = 0.2;
  o.tree_cover = 0.05;
  o.keep_clear = {{1.5, 4.0, 1.2}, {6.5, 4.0, 1.2}};
  CostMap map = generateForest(o);
  std::vector<float> z(map.cells().size());
  for (std::size_t k = 0; k < z.size(); ++k) z[k] = 10.0F + 0.01F * static_cast<float>(k % 40);
  map.setElevation(std::move(z));
  api::toMessage(map, *g_map.mutable_map());
  api::toMessage(RobotState{{1.5, 4.0, 0.0}, 0.0}, *g_state.mutable_state());
  api::toMessage(Pose2{6.5, 4.0, 0.0}, *g_goal.mutable_goal()->mutable_pose());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  v1::ClientMessage message;
  if (!message.ParseFromArray(data, static_cast<int>(size))) return 0;
  api::MapLimits limits;
  limits.max_cells = 4096;  // small maps only: the fuzzer looks for crashes, not slow plans
  const bool keasl = size > 0 && (data[0] & 1) != 0;
  server::Session session(*g_registry->profile(keasl ? "keasl" : "default"), limits,
                          MotionFilter{true, true});
  for (const auto* seed : {&g_map, &g_state, &g_goal}) (void)session.inputs.apply(*seed);
  // A hello's resume record is checked, then the first cycle arbitrates against it.
  const bool resume = message.has_hello() && message.hello().has_resume();
  if (resume && session.inputs.setResume(message.hello().resume())) return 0;
  if (message.has_cycle() || resume) {
    const v1::CycleRequest request = message.has_cycle() ? message.cycle() : v1::CycleRequest{};
    if (session.inputs.applyCycleInputs(request)) return 0;
    auto prepared = session.inputs.prepareCycle(request, 1, SteadyClock::time_point::max());
    if (auto* job = std::get_if<server::CycleJob>(&prepared)) {
      job->max_expansions =
          std::min<std::uint64_t>(job->max_expansions == 0 ? 500 : job->max_expansions, 500);
      const std::atomic<bool> cancel{false};
      v1::CycleResult out;
      std::string route, resume_note;
      (void)session.planner.run(*job, cancel, std::chrono::milliseconds(1000), out, route, resume_note);
    }
    return 0;
  }
  (void)session.inputs.apply(message);
  return 0;
}

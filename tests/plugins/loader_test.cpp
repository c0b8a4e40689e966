// The host-side loader against real plugin .so files, good and broken.
#include "test_support.hpp"
#include "tseasl/core/error.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <gtest/gtest.h>

namespace tseasl::host {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PluginLoader, LoadsTheStateLatticeFromItsSharedObject) {
  PluginLoader loader({test::pluginDir()});
  const auto info = loader.inspect(loader.find("state_lattice"));
  EXPECT_EQ(info.type_name, "state_lattice");
  EXPECT_EQ(info.kind, plugin::PluginKind::kSearchSpace);
  EXPECT_EQ(info.abi_version, plugin::kAbiVersion);
  EXPECT_EQ(info.path.filename(), "tseasl_state_lattice.so");
  auto space = loader.createSearchSpace("state_lattice");
  ASSERT_TRUE(space);
  EXPECT_EQ(space->typeName(), "state_lattice");
  EXPECT_FALSE(space->describeParameters().empty());
}

TEST(PluginLoader, ObjectsKeepTheirLibraryLoadedAfterTheLoaderIsGone) {
  std::shared_ptr<plugin::SearchContext> context;
  {
    auto loader = std::make_unique<PluginLoader>(std::vector<std::filesystem::path>{test::pluginDir()});
    auto space = loader->createSearchSpace("state_lattice");
    ASSERT_TRUE(space->configure(RobotModel::warthog(), {{"precompute_resolution", 0.0}}).ok());
    context = makeContext(space);
  }
  // Manager and loader are gone; the context still runs plugin code.
  auto map = std::make_shared<const CostMap>(test::emptyMap(100, 100, 0.2));
  plugin::PlanResult result;
  ASSERT_TRUE(context->plan({map, {{3, 3, 0}, 0.0}, {15, 15, 0}, false, {}}, {}, result).ok());
  EXPECT_TRUE(result.found);
  context.reset();
}

TEST(PluginLoader, RejectsBrokenPluginsWithClearErrors) {
  PluginLoader loader({test::pluginDir(), test::testPluginDir()});
  EXPECT_NE(errorOf([&] {
              (void)loader.createSearchSpace("does_not_exist");
            }).find("plugin 'does_not_exist' not found"),
            std::string::npos);
  const std::string abi = errorOf([&] { (void)loader.createSearchSpace("wrong_abi"); });
  EXPECT_NE(abi.find("ABI version"), std::string::npos) << abi;
  const std::string factory = errorOf([&] { (void)loader.createSearchSpace("no_factory"); });
  EXPECT_NE(factory.find("no factory"), std::string::npos) << factory;
  const std::string unrelated = errorOf([&] { (void)loader.createSearchSpace("not_a_plugin"); });
  EXPECT_NE(unrelated.find("not a tseasl plugin"), std::string::npos) << unrelated;
  EXPECT_NE(errorOf([&] { (void)loader.createArbiter("state_lattice"); }).find("expected an arbiter"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { (void)loader.createSearchSpace("../evil"); }).find("not a valid plugin name"),
            std::string::npos);
}

TEST(PluginLoader, LoadsOnlyFromThePluginDirectories) {
  PluginLoader loader({test::testPluginDir()});
  const auto outside = test::pluginDir() / "tseasl_state_lattice.so";
  EXPECT_NE(errorOf([&] {
              (void)loader.createSearchSpaceFromFile(outside);
            }).find("outside the plugin directories"),
            std::string::npos);
  EXPECT_NE(errorOf([] { PluginLoader bad({"/nonexistent/plugins"}); }).find("does not exist"),
            std::string::npos);
}

TEST(PluginLoader, DiscoverListsGoodPluginsAndReportsBadOnes) {
  PluginLoader loader({test::pluginDir(), test::testPluginDir()});
  std::vector<std::string> errors;
  const auto found = loader.discover(&errors);
  bool lattice = false;
  for (const auto& f : found) lattice = lattice || f.type_name == "state_lattice";
  EXPECT_TRUE(lattice);
  EXPECT_GE(errors.size(), 3U);  // wrong_abi, no_factory, not_a_plugin
}

TEST(PluginLoader, ExceptionsInsideAPluginBecomeStatuses) {
  PluginLoader loader({test::testPluginDir()});
  auto space = loader.createSearchSpace("throwing");
  auto ctx = makeContext(space);
  plugin::PlanResult result;
  const auto st = ctx->plan({}, {}, result);
  EXPECT_EQ(st.code, plugin::StatusCode::kInternal);
  EXPECT_NE(st.message.find("boom in plan"), std::string::npos);
  PathEvaluation eval;
  EXPECT_EQ(ctx->evaluate({}, eval).code, plugin::StatusCode::kInternal);
}

}  // namespace
}  // namespace tseasl::host

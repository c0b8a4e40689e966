// A plugin with the right ABI version and info but no factory.
#include "tseasl/plugin/export.hpp"

namespace no_factory {
std::uint32_t abiVersion() noexcept {
  return tseasl::plugin::kAbiVersion;
}
tseasl::plugin::PluginInfo pluginInfo() noexcept {
  return {tseasl::plugin::kAbiVersion, tseasl::plugin::PluginKind::kSearchSpace, "no_factory", "test"};
}
}  // namespace no_factory
BOOST_DLL_ALIAS(no_factory::abiVersion, tseasl_abi_version)
BOOST_DLL_ALIAS(no_factory::pluginInfo, tseasl_plugin_info)

// A search space built against another ABI version: the host must refuse it before calling it.
#include "tseasl/plugin/export.hpp"

namespace wrong_abi {
std::uint32_t abiVersion() noexcept {
  return tseasl::plugin::kAbiVersion + 41;
}
tseasl::plugin::PluginInfo pluginInfo() noexcept {
  return {tseasl::plugin::kAbiVersion + 41, tseasl::plugin::PluginKind::kSearchSpace, "wrong_abi", "test"};
}
tseasl::plugin::SearchSpace* create() noexcept {
  return nullptr;
}
}  // namespace wrong_abi
BOOST_DLL_ALIAS(wrong_abi::abiVersion, tseasl_abi_version)
BOOST_DLL_ALIAS(wrong_abi::pluginInfo, tseasl_plugin_info)
BOOST_DLL_ALIAS(wrong_abi::create, tseasl_create_search_space)

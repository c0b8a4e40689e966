#pragma once
// How a plugin shared object exports itself. Each .so exports, under fixed alias names
// (BOOST_DLL_ALIAS), its ABI version, a description, and one factory. The host checks the ABI
// version before it calls anything else.
//
//   #include "tseasl/plugin/export.hpp"
//   class MySpace final : public tseasl::plugin::SearchSpace { ... };
//   TSEASL_EXPORT_SEARCH_SPACE(MySpace, "my_space", "What it does")

#include "tseasl/plugin/arbiter.hpp"
#include "tseasl/plugin/search_space.hpp"

#include <boost/dll/alias.hpp>

#include <cstdint>

namespace tseasl::plugin {

/// Bumped whenever an interface, a struct crossing the boundary, or the export scheme changes.
inline constexpr std::uint32_t kAbiVersion =
    6;  // 2: SearchContext::repair; 3: its detour; 4: skid-steer motions (TrajectoryPoint direction and
        // omega, MotionFilter, cost, cannot); 5: ArbiterContext::resume; 6: PlanResult's
        // heuristic_search and context_bytes

enum class PluginKind : std::uint32_t { kSearchSpace = 1, kArbiter = 2 };

/// Plain data describing a plugin, exported as `tseasl_plugin_info`.
struct PluginInfo {
  std::uint32_t abi_version;
  PluginKind kind;
  const char* type_name;
  const char* description;
};

using AbiVersionFn = std::uint32_t();
using PluginInfoFn = PluginInfo();
using SearchSpaceFactoryFn = SearchSpace*();
using ArbiterFactoryFn = Arbiter*();

/// The alias names the host looks up.
inline constexpr const char* kAbiVersionSymbol = "tseasl_abi_version";
inline constexpr const char* kPluginInfoSymbol = "tseasl_plugin_info";
inline constexpr const char* kSearchSpaceFactorySymbol = "tseasl_create_search_space";
inline constexpr const char* kArbiterFactorySymbol = "tseasl_create_arbiter";

}  // namespace tseasl::plugin

#define TSEASL_PLUGIN_DETAIL_EXPORT(Class, Base, Kind, TypeName, Description, Factory)                 \
  namespace tseasl_plugin_exports {                                                                    \
  inline std::uint32_t abiVersion() noexcept {                                                         \
    return ::tseasl::plugin::kAbiVersion;                                                              \
  }                                                                                                    \
  inline ::tseasl::plugin::PluginInfo pluginInfo() noexcept {                                          \
    return {::tseasl::plugin::kAbiVersion, ::tseasl::plugin::PluginKind::Kind, TypeName, Description}; \
  }                                                                                                    \
  inline Base* create() noexcept {                                                                     \
    try {                                                                                              \
      return new Class();                                                                              \
    } catch (...) {                                                                                    \
      return nullptr;                                                                                  \
    }                                                                                                  \
  }                                                                                                    \
  }                                                                                                    \
  BOOST_DLL_ALIAS(tseasl_plugin_exports::abiVersion, tseasl_abi_version)                               \
  BOOST_DLL_ALIAS(tseasl_plugin_exports::pluginInfo, tseasl_plugin_info)                               \
  BOOST_DLL_ALIAS(tseasl_plugin_exports::create, Factory)

/// Exports a search space class (default-constructible, derived from SearchSpace).
#define TSEASL_EXPORT_SEARCH_SPACE(Class, TypeName, Description)                                         \
  TSEASL_PLUGIN_DETAIL_EXPORT(Class, ::tseasl::plugin::SearchSpace, kSearchSpace, TypeName, Description, \
                              tseasl_create_search_space)

/// Exports an arbiter class (default-constructible, derived from Arbiter).
#define TSEASL_EXPORT_ARBITER(Class, TypeName, Description)                                      \
  TSEASL_PLUGIN_DETAIL_EXPORT(Class, ::tseasl::plugin::Arbiter, kArbiter, TypeName, Description, \
                              tseasl_create_arbiter)

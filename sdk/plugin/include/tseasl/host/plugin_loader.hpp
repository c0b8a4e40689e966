#pragma once
// The host side of the plugin boundary: finds plugin shared objects in the configured plugin
// directories, loads each library once (by canonical path), checks its ABI version before
// anything else, and hands out objects whose deleters keep their library loaded while they live.
// Throws tseasl::Error with a message naming the plugin and what is wrong.

#include "tseasl/plugin/arbiter.hpp"
#include "tseasl/plugin/export.hpp"
#include "tseasl/plugin/search_space.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace boost::dll {
class shared_library;
}

namespace tseasl::host {

/// What a plugin file says about itself.
struct PluginFileInfo {
  std::filesystem::path path;  ///< canonical
  std::string type_name;
  plugin::PluginKind kind = plugin::PluginKind::kSearchSpace;
  std::uint32_t abi_version = 0;
  std::string description;
};

/// The file name of a plugin type: tseasl_<type>.so.
[[nodiscard]] std::string pluginFileName(const std::string& type_name);

class PluginLoader {
 public:
  /// Directories are canonicalised; ones that do not exist are an error.
  explicit PluginLoader(std::vector<std::filesystem::path> plugin_dirs);
  ~PluginLoader();
  PluginLoader(const PluginLoader&) = delete;
  PluginLoader& operator=(const PluginLoader&) = delete;

  [[nodiscard]] const std::vector<std::filesystem::path>& pluginDirs() const { return dirs_; }

  /// The canonical path of tseasl_<type>.so in the first plugin directory that has it.
  [[nodiscard]] std::filesystem::path find(const std::string& type_name) const;
  /// Loads a plugin file (which must lie in a plugin directory) and reads its info.
  [[nodiscard]] PluginFileInfo inspect(const std::filesystem::path& file);
  /// Every plugin file in the plugin directories, with its info (files that fail to load are
  /// reported in `errors`).
  [[nodiscard]] std::vector<PluginFileInfo> discover(std::vector<std::string>* errors = nullptr);

  [[nodiscard]] std::shared_ptr<plugin::SearchSpace> createSearchSpace(const std::string& type_name);
  [[nodiscard]] std::shared_ptr<plugin::Arbiter> createArbiter(const std::string& type_name);
  /// The same from an explicit file path (which must lie in a plugin directory).
  [[nodiscard]] std::shared_ptr<plugin::SearchSpace> createSearchSpaceFromFile(
      const std::filesystem::path& file);
  [[nodiscard]] std::shared_ptr<plugin::Arbiter> createArbiterFromFile(const std::filesystem::path& file);

 private:
  std::shared_ptr<boost::dll::shared_library> load(const std::filesystem::path& file);
  PluginFileInfo checkedInfo(const std::shared_ptr<boost::dll::shared_library>& lib,
                             const std::filesystem::path& file, plugin::PluginKind expected);

  std::vector<std::filesystem::path> dirs_;
  std::mutex mutex_;
  std::map<std::filesystem::path, std::weak_ptr<boost::dll::shared_library>> libraries_;
};

/// A session context that keeps its manager (and so its library) alive. Throws tseasl::Error
/// with the plugin's status message when the plugin cannot create one.
[[nodiscard]] std::shared_ptr<plugin::SearchContext> makeContext(std::shared_ptr<plugin::SearchSpace> space);
[[nodiscard]] std::shared_ptr<plugin::ArbiterContext> makeContext(std::shared_ptr<plugin::Arbiter> arbiter);

/// The plugin directory next to the running executable, <exe>/../lib/tseasl/plugins (the same in
/// the build tree and when installed), if it exists.
[[nodiscard]] std::vector<std::filesystem::path> defaultPluginDirs();

}  // namespace tseasl::host

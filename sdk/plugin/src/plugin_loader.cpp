#include "tseasl/host/plugin_loader.hpp"

#include "tseasl/core/error.hpp"

#include <boost/dll/shared_library.hpp>

#include <unistd.h>
#include <system_error>

namespace tseasl::host {
namespace fs = std::filesystem;
using plugin::PluginKind;

std::string pluginFileName(const std::string& type_name) {
  return "tseasl_" + type_name + ".so";
}

PluginLoader::PluginLoader(std::vector<fs::path> plugin_dirs) {
  for (const auto& d : plugin_dirs) {
    std::error_code ec;
    const fs::path canonical = fs::canonical(d, ec);
    if (ec || !fs::is_directory(canonical)) throw Error("plugin directory " + d.string() + " does not exist");
    dirs_.push_back(canonical);
  }
}

PluginLoader::~PluginLoader() = default;

fs::path PluginLoader::find(const std::string& type_name) const {
  if (type_name.empty() || type_name.find('/') != std::string::npos ||
      type_name.find("..") != std::string::npos) {
    throw Error("plugin type '" + type_name + "' is not a valid plugin name");
  }
  for (const auto& d : dirs_) {
    const fs::path candidate = d / pluginFileName(type_name);
    std::error_code ec;
    if (fs::exists(candidate, ec)) return fs::canonical(candidate);
  }
  std::string searched;
  for (const auto& d : dirs_) searched += (searched.empty() ? "" : ", ") + d.string();
  throw Error("plugin '" + type_name + "' not found: no " + pluginFileName(type_name) + " in " +
              (searched.empty() ? std::string("(no plugin directories)") : searched));
}

std::shared_ptr<boost::dll::shared_library> PluginLoader::load(const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(file, ec);
  if (ec) throw Error("plugin file " + file.string() + " does not exist");
  bool inside = false;
  for (const auto& d : dirs_) {
    const auto rel = canonical.lexically_relative(d);
    inside = inside || (!rel.empty() && *rel.begin() != "..");
  }
  if (!inside) throw Error("plugin file " + canonical.string() + " is outside the plugin directories");
  std::lock_guard lock(mutex_);
  if (auto existing = libraries_[canonical].lock()) return existing;
  auto lib = std::make_shared<boost::dll::shared_library>();
  boost::dll::fs::error_code load_ec;
  lib->load(canonical, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local, load_ec);
  if (load_ec) throw Error("plugin " + canonical.string() + " cannot be loaded: " + load_ec.message());
  libraries_[canonical] = lib;
  return lib;
}

PluginFileInfo PluginLoader::checkedInfo(const std::shared_ptr<boost::dll::shared_library>& lib,
                                         const fs::path& file, PluginKind expected) {
  const std::string name = file.filename().string();
  if (!lib->has(plugin::kAbiVersionSymbol)) {
    throw Error("plugin " + name + " exports no " + plugin::kAbiVersionSymbol + " (not a tseasl plugin)");
  }
  const std::uint32_t abi = lib->get_alias<plugin::AbiVersionFn>(plugin::kAbiVersionSymbol)();
  if (abi != plugin::kAbiVersion) {
    throw Error("plugin " + name + " was built for ABI version " + std::to_string(abi) +
                ", this host needs version " + std::to_string(plugin::kAbiVersion) + "; rebuild it");
  }
  if (!lib->has(plugin::kPluginInfoSymbol))
    throw Error("plugin " + name + " exports no " + plugin::kPluginInfoSymbol);
  const plugin::PluginInfo raw = lib->get_alias<plugin::PluginInfoFn>(plugin::kPluginInfoSymbol)();
  PluginFileInfo info{file, raw.type_name != nullptr ? raw.type_name : "", raw.kind, abi,
                      raw.description != nullptr ? raw.description : ""};
  if (expected != PluginKind{} && raw.kind != expected) {
    throw Error("plugin " + name + " is " +
                (raw.kind == PluginKind::kArbiter ? "an arbiter" : "a search space") + ", expected " +
                (expected == PluginKind::kArbiter ? "an arbiter" : "a search space"));
  }
  const char* factory =
      raw.kind == PluginKind::kArbiter ? plugin::kArbiterFactorySymbol : plugin::kSearchSpaceFactorySymbol;
  if (!lib->has(factory)) throw Error("plugin " + name + " exports no factory " + factory);
  return info;
}

PluginFileInfo PluginLoader::inspect(const fs::path& file) {
  auto lib = load(file);
  return checkedInfo(lib, fs::canonical(file), PluginKind{});
}

std::vector<PluginFileInfo> PluginLoader::discover(std::vector<std::string>* errors) {
  std::vector<PluginFileInfo> out;
  for (const auto& d : dirs_) {
    for (const auto& entry : fs::directory_iterator(d)) {
      const auto fname = entry.path().filename().string();
      if (fname.rfind("tseasl_", 0) != 0 || entry.path().extension() != ".so") continue;
      try {
        out.push_back(inspect(entry.path()));
      } catch (const Error& e) {
        if (errors != nullptr) errors->push_back(e.what());
      }
    }
  }
  return out;
}

std::shared_ptr<plugin::SearchSpace> PluginLoader::createSearchSpaceFromFile(const fs::path& file) {
  auto lib = load(file);
  checkedInfo(lib, fs::canonical(file), PluginKind::kSearchSpace);
  auto& factory = lib->get_alias<plugin::SearchSpaceFactoryFn>(plugin::kSearchSpaceFactorySymbol);
  plugin::SearchSpace* raw = factory();
  if (raw == nullptr) throw Error("plugin " + file.filename().string() + ": factory failed");
  // The deleter owns the library handle: the code of ~SearchSpace stays mapped until it ran.
  return {raw, [lib](plugin::SearchSpace* p) { delete p; }};
}

std::shared_ptr<plugin::Arbiter> PluginLoader::createArbiterFromFile(const fs::path& file) {
  auto lib = load(file);
  checkedInfo(lib, fs::canonical(file), PluginKind::kArbiter);
  auto& factory = lib->get_alias<plugin::ArbiterFactoryFn>(plugin::kArbiterFactorySymbol);
  plugin::Arbiter* raw = factory();
  if (raw == nullptr) throw Error("plugin " + file.filename().string() + ": factory failed");
  return {raw, [lib](plugin::Arbiter* p) { delete p; }};
}

std::shared_ptr<plugin::SearchSpace> PluginLoader::createSearchSpace(const std::string& type_name) {
  return createSearchSpaceFromFile(find(type_name));
}

std::shared_ptr<plugin::Arbiter> PluginLoader::createArbiter(const std::string& type_name) {
  return createArbiterFromFile(find(type_name));
}

std::shared_ptr<plugin::SearchContext> makeContext(std::shared_ptr<plugin::SearchSpace> space) {
  std::unique_ptr<plugin::SearchContext> ctx;
  if (auto st = space->createContext(ctx); !st.ok() || !ctx) {
    throw Error("search space " + space->typeName() + ": cannot create a context: " + st.toString());
  }
  return {ctx.release(), [space](plugin::SearchContext* c) { delete c; }};
}

std::shared_ptr<plugin::ArbiterContext> makeContext(std::shared_ptr<plugin::Arbiter> arbiter) {
  std::unique_ptr<plugin::ArbiterContext> ctx;
  if (auto st = arbiter->createContext(ctx); !st.ok() || !ctx) {
    throw Error("arbiter " + arbiter->typeName() + ": cannot create a context: " + st.toString());
  }
  return {ctx.release(), [arbiter](plugin::ArbiterContext* c) { delete c; }};
}

std::vector<fs::path> defaultPluginDirs() {
  std::vector<fs::path> out;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return out;
  // The build tree mirrors the installed layout: <prefix>/bin/exe, <prefix>/lib/tseasl/plugins.
  const fs::path candidate = exe.parent_path().parent_path() / TSEASL_PLUGIN_RELDIR;
  if (fs::is_directory(candidate, ec)) out.push_back(candidate);
  return out;
}

}  // namespace tseasl::host

// rave/loader.hpp - finds plugin libraries, checks them and registers their plugins.
//
// A library is dlopen()ed with RTLD_NOW | RTLD_LOCAL (unresolved symbols fail at load time, and
// two plugins may use different versions of one dependency), its `rave_plugin_entry` is called
// and its ABI major compared with the host's. Plugins are registered by id; two libraries that
// provide the same id are an error, never a silent choice. PluginLibrary and the *_problem
// checks below are the one implementation of those steps: the registry runs them in a row, the
// conformance suite (rave/conformance/suite.hpp) one check at a time.
//
// Search order (first to last): the config's `plugin_path`, then the folders in the environment
// variable RAVE_PLUGIN_PATH (':'-separated), then the install's `lib/rave/plugins` beside the
// executable or, in a build tree, the build's plugin folder. Each entry may be a folder (every
// `lib*.so` in it is loaded) or one library file.
//
// Instances are made and called through rave/plugins/client.hpp (PluginInstance).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "rave/config.hpp"
#include "rave/plugin.h"
#include "rave/plugins/abi_text.hpp"
#include "rave/plugins/client.hpp"

namespace rave {

struct PluginInfo {
  const rave_plugin_descriptor* descriptor = nullptr;
  std::filesystem::path library;
  rave_version abi_version{};
};

// The folder of the running executable (/proc/self/exe), empty when unknown: where an install's
// other parts are found (lib/rave/plugins here, share/rave/tools for the experiment's plots).
std::filesystem::path executable_dir();

// One dlopen()ed plugin library; dlclose()d on destruction unless released.
class PluginLibrary {
 public:
  // Throws PluginError "<file>: not a loadable shared library: <why>".
  explicit PluginLibrary(const std::filesystem::path& file);
  ~PluginLibrary();
  PluginLibrary(PluginLibrary&& other) noexcept;
  PluginLibrary& operator=(PluginLibrary&&) = delete;
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  // The exported rave_plugin_entry; throws PluginError "<file>: no entry symbol ...".
  rave_plugin_entry_fn entry() const;
  const std::filesystem::path& file() const { return file_; }
  // Keeps the library loaded for the rest of the process and returns its handle.
  void* release();

 private:
  std::filesystem::path file_;
  void* handle_ = nullptr;
};

// Each returns "" when acceptable, else what is wrong (without the library's name).
// Another ABI major than the host's (any minor is accepted).
std::string abi_version_problem(const rave_version& library_version);
// The table's struct_size and its plugin list pointer.
std::string library_table_problem(const rave_library& table);
// What the loader needs of a descriptor: struct_size, an id of [a-z0-9_], a known kind, create.
std::string descriptor_problem(const rave_plugin_descriptor& descriptor);
// Descriptor `index` of a library's table, stepping by the library's own descriptor size (its
// first descriptor's struct_size, at least the 1.0 size): a library built for ABI 1.0 lays out
// its array at the 1.0 stride, shorter than this host's sizeof(rave_plugin_descriptor). Every
// host reader of `plugins` goes through this.
const rave_plugin_descriptor& library_plugin(const rave_library& table, uint32_t index);

class PluginRegistry {
 public:
  PluginRegistry() = default;
  ~PluginRegistry();
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  // The search path described above, for a config (may be nullptr: no plugin_path).
  static std::vector<std::filesystem::path> search_path(const Config* config);
  // The last entry of every search path: the install's lib/rave/plugins, else the build's plugin
  // folder; empty when neither exists. The plugins that come with this rave.
  static std::filesystem::path bundled_path();

  // Loads every library of every entry of `path`, in order. Throws PluginError.
  void load_path(const std::vector<std::filesystem::path>& path);
  // Loads one library file. Throws PluginError.
  void load_library(const std::filesystem::path& library);

  // The plugin with this id and kind; throws PluginError naming what is available.
  const PluginInfo& find(std::string_view id, rave_plugin_kind kind) const;
  const std::vector<PluginInfo>& plugins() const { return plugins_; }

 private:
  std::vector<void*> handles_;
  std::vector<std::filesystem::path> loaded_;
  std::vector<PluginInfo> plugins_;
};

}  // namespace rave

// rave/loader.hpp - finds plugin libraries, checks them and makes plugin instances.
//
// A library is dlopen()ed with RTLD_NOW | RTLD_LOCAL (unresolved symbols fail at load time, and
// two plugins may use different versions of one dependency), its `rave_plugin_entry` is called
// and its ABI major compared with the host's. Plugins are registered by id; two libraries that
// provide the same id are an error, never a silent choice.
//
// Search order (first to last): the config's `plugin_path`, then the folders in the environment
// variable RAVE_PLUGIN_PATH (':'-separated), then the install's `lib/rave/plugins` beside the
// executable or, in a build tree, the build's plugin folder. Each entry may be a folder (every
// `lib*.so` in it is loaded) or one library file.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rave/config.hpp"
#include "rave/error.hpp"
#include "rave/plugin.h"

namespace rave {

// A plugin library failed to load or is not acceptable; the message names the library path.
class PluginError : public InputError {
 public:
  using InputError::InputError;
};

struct PluginInfo {
  const rave_plugin_descriptor* descriptor = nullptr;
  std::filesystem::path library;
  rave_version abi_version{};
};

const char* kind_name(rave_plugin_kind kind);

class PluginRegistry {
 public:
  PluginRegistry() = default;
  ~PluginRegistry();
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  // The search path described above, for a config (may be nullptr: no plugin_path).
  static std::vector<std::filesystem::path> search_path(const Config* config);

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

// An owned plugin instance (destroyed with the plugin's own destroy).
class PluginInstance {
 public:
  // Creates the plugin named by `selection` with its options. `config_file` is used in error
  // messages, which name the file and the line of the offending key. Throws InputError.
  PluginInstance(const PluginRegistry& registry, const PluginSelection& selection,
                 rave_plugin_kind kind, const std::filesystem::path& config_file);
  ~PluginInstance();
  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;

  rave_plugin_instance* get() const { return instance_; }
  const PluginInfo& info() const { return *info_; }
  const std::string& id() const { return id_; }
  std::string last_error() const;

 private:
  rave_plugin_instance* instance_ = nullptr;
  const PluginInfo* info_ = nullptr;
  std::string id_;
};

}  // namespace rave

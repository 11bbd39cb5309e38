#include "rave/loader.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#ifndef RAVE_BUILD_PLUGIN_DIR
#define RAVE_BUILD_PLUGIN_DIR ""
#endif

namespace rave {

namespace {

std::string version_string(const rave_version& v) {
  return std::to_string(v.major) + "." + std::to_string(v.minor) + "." + std::to_string(v.patch);
}

std::filesystem::path executable_dir() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path() : self.parent_path();
}

bool valid_id(const char* id) {
  if (id == nullptr || *id == '\0') return false;
  for (const char* c = id; *c != '\0'; ++c) {
    if (!((*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || *c == '_')) return false;
  }
  return true;
}

}  // namespace

const char* kind_name(rave_plugin_kind kind) {
  switch (kind) {
    case RAVE_PLUGIN_KIND_OUTLIER_REJECTOR: return "rejector";
    case RAVE_PLUGIN_KIND_SOLVER: return "solver";
    default: return "unknown";
  }
}

PluginRegistry::~PluginRegistry() {
  // Plugins are unloaded in reverse order of loading; instances must be gone by now.
  for (auto it = handles_.rbegin(); it != handles_.rend(); ++it) dlclose(*it);
}

std::vector<std::filesystem::path> PluginRegistry::search_path(const Config* config) {
  std::vector<std::filesystem::path> path;
  if (config != nullptr) path = config->plugin_path;
  if (const char* env = std::getenv("RAVE_PLUGIN_PATH"); env != nullptr) {
    std::string_view rest(env);
    while (!rest.empty()) {
      const std::size_t colon = rest.find(':');
      const std::string_view entry = rest.substr(0, colon);
      if (!entry.empty()) path.emplace_back(std::string(entry));
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  const std::filesystem::path installed = executable_dir() / ".." / "lib" / "rave" / "plugins";
  std::error_code error;
  if (std::filesystem::is_directory(installed, error)) {
    path.push_back(installed);
  } else if (std::strlen(RAVE_BUILD_PLUGIN_DIR) > 0) {
    path.emplace_back(RAVE_BUILD_PLUGIN_DIR);
  }
  return path;
}

void PluginRegistry::load_path(const std::vector<std::filesystem::path>& path) {
  for (const auto& entry : path) {
    std::error_code error;
    if (std::filesystem::is_directory(entry, error)) {
      std::vector<std::filesystem::path> libraries;
      for (const auto& file : std::filesystem::directory_iterator(entry, error)) {
        const std::string name = file.path().filename().string();
        if (name.rfind("lib", 0) == 0 && file.path().extension() == ".so") {
          libraries.push_back(file.path());
        }
      }
      std::sort(libraries.begin(), libraries.end());
      for (const auto& library : libraries) load_library(library);
    } else if (std::filesystem::exists(entry, error)) {
      load_library(entry);
    } else {
      throw PluginError(entry.string() + ": plugin path entry does not exist (expected a folder "
                        "of plugin libraries or a library file)");
    }
  }
}

void PluginRegistry::load_library(const std::filesystem::path& library) {
  std::error_code error;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(library, error);
  if (std::find(loaded_.begin(), loaded_.end(), canonical) != loaded_.end()) return;
  const std::string name = library.string();
  if (!std::filesystem::exists(library, error)) {
    throw PluginError(name + ": plugin library not found");
  }
  if (!std::filesystem::is_regular_file(canonical, error)) {
    throw PluginError(name + ": expected a plugin library file, found something else");
  }
  void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw PluginError(name + ": not a loadable shared library: " + (why ? why : "unknown reason"));
  }
  dlerror();
  void* symbol = dlsym(handle, RAVE_PLUGIN_ENTRY_SYMBOL);
  if (symbol == nullptr) {
    dlclose(handle);
    throw PluginError(name + ": no entry symbol '" RAVE_PLUGIN_ENTRY_SYMBOL
                      "': not a rave plugin library (or built without exporting it)");
  }
  auto entry = reinterpret_cast<rave_plugin_entry_fn>(symbol);
  const rave_library* table = entry();
  if (table == nullptr) {
    dlclose(handle);
    throw PluginError(name + ": " RAVE_PLUGIN_ENTRY_SYMBOL "() returned NULL");
  }
  if (table->abi_version.major != RAVE_ABI_VERSION_MAJOR) {
    const std::string found = version_string(table->abi_version);
    dlclose(handle);
    throw PluginError(name + ": built for rave plugin ABI " + found + ", but this rave uses ABI " +
                      version_string({RAVE_ABI_VERSION_MAJOR, RAVE_ABI_VERSION_MINOR,
                                      RAVE_ABI_VERSION_PATCH}) +
                      " (the major versions must match): rebuild the plugin against this rave");
  }
  if (table->struct_size < sizeof(rave_library) ||
      (table->plugin_count > 0 && table->plugins == nullptr)) {
    dlclose(handle);
    throw PluginError(name + ": malformed library table (struct_size " +
                      std::to_string(table->struct_size) + ", " +
                      std::to_string(table->plugin_count) + " plugins)");
  }
  std::vector<PluginInfo> found;
  for (uint32_t i = 0; i < table->plugin_count; ++i) {
    const rave_plugin_descriptor* d = &table->plugins[i];
    const bool known_kind =
        d->kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR || d->kind == RAVE_PLUGIN_KIND_SOLVER;
    if (d->struct_size < sizeof(rave_plugin_descriptor) || !valid_id(d->id) || d->create == nullptr ||
        !known_kind) {
      dlclose(handle);
      throw PluginError(name + ": plugin " + std::to_string(i) +
                        " has a malformed descriptor (expected an id of [a-z0-9_], a known kind "
                        "and a create function)");
    }
    for (const PluginInfo& p : plugins_) {
      if (std::strcmp(p.descriptor->id, d->id) == 0) {
        // The message is built before dlclose: d->id lives in the library being unloaded.
        const std::string message = name + ": duplicate plugin id '" + d->id +
                                    "', already provided by " + p.library.string();
        dlclose(handle);
        throw PluginError(message);
      }
    }
    found.push_back({d, canonical, table->abi_version});
  }
  handles_.push_back(handle);
  loaded_.push_back(canonical);
  plugins_.insert(plugins_.end(), found.begin(), found.end());
}

const PluginInfo& PluginRegistry::find(std::string_view id, rave_plugin_kind kind) const {
  std::string available;
  for (const PluginInfo& p : plugins_) {
    if (p.descriptor->kind != kind) continue;
    if (id == p.descriptor->id) return p;
    available += (available.empty() ? "" : ", ") + std::string(p.descriptor->id);
  }
  for (const PluginInfo& p : plugins_) {
    if (id == p.descriptor->id) {
      throw PluginError("plugin '" + std::string(id) + "' (" + p.library.string() + ") is a " +
                        kind_name(p.descriptor->kind) + ", expected a " + kind_name(kind));
    }
  }
  throw PluginError("unknown " + std::string(kind_name(kind)) + " plugin '" + std::string(id) +
                    "'; available: " + (available.empty() ? "none (check the plugin path)" : available));
}

PluginInstance::PluginInstance(const PluginRegistry& registry, const PluginSelection& selection,
                               rave_plugin_kind kind, const std::filesystem::path& config_file)
    : id_(selection.id) {
  const std::string where =
      config_file.string() + (selection.line > 0 ? ":" + std::to_string(selection.line) : "");
  try {
    info_ = &registry.find(selection.id, kind);
  } catch (const PluginError& e) {
    throw PluginError(where + ": key '" + selection.table + ".plugin': " + e.what());
  }
  std::vector<rave_config_entry> entries;
  for (const PluginOption& o : selection.options) {
    rave_config_entry e{};
    e.struct_size = sizeof(rave_config_entry);
    e.type = o.type;
    e.key = o.key.c_str();
    e.int_value = o.int_value;
    e.double_value = o.double_value;
    e.string_value = o.type == RAVE_VALUE_STRING ? o.string_value.c_str() : nullptr;
    entries.push_back(e);
  }
  rave_config config{sizeof(rave_config), static_cast<uint32_t>(entries.size()),
                     entries.empty() ? nullptr : entries.data()};
  char message[1024] = {0};
  rave_create_error error{sizeof(rave_create_error), sizeof message, message, -1};
  const rave_status status = info_->descriptor->create(&config, &instance_, &error);
  if (status != RAVE_STATUS_OK || instance_ == nullptr) {
    std::string at = config_file.string();
    if (error.entry_index >= 0 && static_cast<std::size_t>(error.entry_index) < selection.options.size()) {
      at += ":" + std::to_string(selection.options[static_cast<std::size_t>(error.entry_index)].line);
    } else if (selection.line > 0) {
      at += ":" + std::to_string(selection.line);
    }
    instance_ = nullptr;
    throw InputError(at + ": [" + selection.table + "] plugin '" + selection.id + "' (" +
                     info_->library.string() + ") refused its configuration: " +
                     (message[0] != '\0' ? message : "no reason given") + " (status " +
                     std::to_string(status) + ")");
  }
  const bool has_call = kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR ? instance_->reject != nullptr
                                                                  : instance_->solve != nullptr;
  if (instance_->struct_size < sizeof(rave_plugin_instance) || instance_->destroy == nullptr ||
      instance_->last_error == nullptr || !has_call) {
    if (instance_->destroy != nullptr) instance_->destroy(instance_);
    instance_ = nullptr;
    throw PluginError(info_->library.string() + ": plugin '" + selection.id +
                      "' made a malformed instance (missing destroy, last_error or " +
                      (kind == RAVE_PLUGIN_KIND_SOLVER ? "solve" : "reject") + ")");
  }
}

PluginInstance::~PluginInstance() {
  if (instance_ != nullptr) instance_->destroy(instance_);
}

std::string PluginInstance::last_error() const {
  const char* message = instance_->last_error(instance_);
  return message != nullptr && *message != '\0' ? message : "no message";
}

}  // namespace rave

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

std::filesystem::path executable_dir() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path() : self.parent_path();
}

PluginLibrary::PluginLibrary(const std::filesystem::path& file) : file_(file) {
  handle_ = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle_ == nullptr) {
    const char* why = dlerror();
    throw PluginError(file.string() +
                      ": not a loadable shared library: " + (why ? why : "unknown reason"));
  }
}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

PluginLibrary::PluginLibrary(PluginLibrary&& other) noexcept
    : file_(std::move(other.file_)), handle_(other.handle_) {
  other.handle_ = nullptr;
}

rave_plugin_entry_fn PluginLibrary::entry() const {
  dlerror();
  void* symbol = dlsym(handle_, RAVE_PLUGIN_ENTRY_SYMBOL);
  if (symbol == nullptr) {
    throw PluginError(file_.string() +
                      ": no entry symbol '" RAVE_PLUGIN_ENTRY_SYMBOL
                      "': not a rave plugin library (or built without exporting it)");
  }
  return reinterpret_cast<rave_plugin_entry_fn>(symbol);
}

void* PluginLibrary::release() {
  void* handle = handle_;
  handle_ = nullptr;
  return handle;
}

std::string abi_version_problem(const rave_version& library_version) {
  if (library_version.major == RAVE_ABI_VERSION_MAJOR) return {};
  return "built for rave plugin ABI " + version_string(library_version) +
         ", but this rave uses ABI " + version_string(host_abi_version()) +
         " (the major versions must match): rebuild the plugin against this rave";
}

std::string library_table_problem(const rave_library& table) {
  if (table.struct_size < sizeof(rave_library)) {
    return "malformed library table: struct_size " + std::to_string(table.struct_size) + " < " +
           std::to_string(sizeof(rave_library));
  }
  if (table.plugin_count > 0 && table.plugins == nullptr) {
    return "malformed library table: " + std::to_string(table.plugin_count) +
           " plugins but the list is NULL";
  }
  return {};
}

// The size of a 1.0 descriptor: everything up to `create` (1.1 appended `capabilities`).
constexpr std::size_t kDescriptorSize_1_0 =
    offsetof(rave_plugin_descriptor, create) + sizeof(rave_plugin_descriptor::create);

const rave_plugin_descriptor& library_plugin(const rave_library& table, uint32_t index) {
  // The array's stride is the library's own sizeof(rave_plugin_descriptor), which its first
  // descriptor's struct_size records: a 1.0 library's descriptors are shorter than the host's.
  const std::size_t stride =
      std::max<std::size_t>(table.plugins[0].struct_size, kDescriptorSize_1_0);
  const auto* bytes = reinterpret_cast<const unsigned char*>(table.plugins);
  return *reinterpret_cast<const rave_plugin_descriptor*>(bytes + index * stride);
}

std::string descriptor_problem(const rave_plugin_descriptor& d) {
  if (d.struct_size < kDescriptorSize_1_0) {
    return "struct_size " + std::to_string(d.struct_size) + " < " +
           std::to_string(kDescriptorSize_1_0) + " (the ABI 1.0 descriptor)";
  }
  if (!is_valid_plugin_id(d.id)) return "id is not [a-z0-9_]+";
  if (d.kind != RAVE_PLUGIN_KIND_OUTLIER_REJECTOR && d.kind != RAVE_PLUGIN_KIND_SOLVER) {
    return "unknown kind " + std::to_string(d.kind);
  }
  if (d.create == nullptr) return "no create function";
  return {};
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
  if (auto bundled = bundled_path(); !bundled.empty()) path.push_back(std::move(bundled));
  return path;
}

std::filesystem::path PluginRegistry::bundled_path() {
  const std::filesystem::path installed = executable_dir() / ".." / "lib" / "rave" / "plugins";
  std::error_code error;
  if (std::filesystem::is_directory(installed, error)) return installed;
  return RAVE_BUILD_PLUGIN_DIR;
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
      throw PluginError(entry.string() +
                        ": plugin path entry does not exist (expected a folder "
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
  PluginLibrary opened(canonical);
  const rave_library* table = opened.entry()();
  if (table == nullptr) throw PluginError(name + ": " RAVE_PLUGIN_ENTRY_SYMBOL "() returned NULL");
  if (std::string problem = abi_version_problem(table->abi_version); !problem.empty()) {
    throw PluginError(name + ": " + problem);
  }
  if (std::string problem = library_table_problem(*table); !problem.empty()) {
    throw PluginError(name + ": " + problem);
  }
  std::vector<PluginInfo> found;
  for (uint32_t i = 0; i < table->plugin_count; ++i) {
    const rave_plugin_descriptor* d = &library_plugin(*table, i);
    if (std::string problem = descriptor_problem(*d); !problem.empty()) {
      throw PluginError(name + ": plugin " + std::to_string(i) + " has a malformed descriptor (" +
                        problem + ")");
    }
    for (const PluginInfo& p : plugins_) {
      if (std::strcmp(p.descriptor->id, d->id) == 0) {
        // Thrown before `opened` unloads the library that d->id lives in.
        throw PluginError(name + ": duplicate plugin id '" + d->id + "', already provided by " +
                          p.library.string());
      }
    }
    found.push_back({d, canonical, table->abi_version});
  }
  handles_.push_back(opened.release());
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
  throw PluginError(
      "unknown " + std::string(kind_name(kind)) + " plugin '" + std::string(id) +
      "'; available: " + (available.empty() ? "none (check the plugin path)" : available));
}

}  // namespace rave

// The accuracy tests' one plugin registry: every plugin on the default search path (the build's
// own plugins), loaded once per process and shared by the tests of that process.
#pragma once

#include <memory>
#include <mutex>

#include "rave/loader.hpp"

namespace rave::test {

inline const PluginRegistry& bundled_registry() {
  static std::once_flag once;
  static std::unique_ptr<PluginRegistry> registry;
  std::call_once(once, [] {
    registry = std::make_unique<PluginRegistry>();
    registry->load_path(PluginRegistry::search_path(nullptr));
  });
  return *registry;
}

}  // namespace rave::test

// rave plugins: what the host finds on the plugin path.
#include <cstdio>

#include "args.hpp"
#include "rave/config.hpp"
#include "rave/loader.hpp"

namespace rave::cli {

namespace {
constexpr const char* kPluginsUsage =
    "usage: rave plugins [--config FILE] [--options]\n"
    "\n"
    "Lists every plugin on the plugin path: id, kind, version, library.\n"
    "The path is the config's [pipeline] plugin_path, then $RAVE_PLUGIN_PATH (':'-separated),\n"
    "then the install's (or build's) plugin folder.\n"
    "\n"
    "  --config FILE   also search the plugin_path of this config\n"
    "  --options       list each plugin's options with their defaults\n";
}

int run_plugins(int argc, char** argv) {
  const Args args(argc, argv, 2, {"--config"}, {"--options"});
  if (args.print_help(kPluginsUsage)) return 0;
  args.refuse_positional();
  Config config;
  const bool has_config = args.has("--config");
  if (has_config) config = load_config(args.value("--config"));
  PluginRegistry registry;
  registry.load_path(PluginRegistry::search_path(has_config ? &config : nullptr));
  std::printf("%-16s %-9s %-8s %s\n", "id", "kind", "version", "library");
  for (const PluginInfo& p : registry.plugins()) {
    std::printf("%-16s %-9s %-8s %s\n", p.descriptor->id, kind_name(p.descriptor->kind),
                p.descriptor->version ? p.descriptor->version : "?", p.library.c_str());
    if (!args.flag("--options")) continue;
    if (p.descriptor->description) std::printf("    %s\n", p.descriptor->description);
    for (uint32_t i = 0; i < p.descriptor->option_count; ++i) {
      const rave_option_info& o = p.descriptor->options[i];
      std::printf("    %s = %s\n        %s\n", o.key, o.default_value ? o.default_value : "",
                  o.help ? o.help : "");
    }
  }
  if (registry.plugins().empty()) std::fprintf(stderr, "rave plugins: no plugins found\n");
  return 0;
}

}  // namespace rave::cli

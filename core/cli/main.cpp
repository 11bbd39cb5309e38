// rave: radar ego-velocity estimation from the command line.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "args.hpp"
#include "rave/error.hpp"

namespace {

constexpr const char* kMainUsage =
    "usage: rave <command> [options]\n"
    "\n"
    "commands:\n"
    "  estimate      estimate the radar's velocity for every scan of a sequence\n"
    "  convert       write any source (RadarScenes, nuScenes, bag, ...) as canonical CSV\n"
    "  eval          score estimates against ground truth (RMSE, MAE, coverage)\n"
    "  odometry      integrate the vehicle's motion into a trajectory (TUM)\n"
    "  experiment    run pipelines x sequences and write result tables (and plots)\n"
    "  plugins       list the plugins found on the plugin path\n"
    "  plugin-check  run the plugin ABI conformance suite over a plugin library\n"
    "\n"
    "`rave <command> --help` describes each command.\n";

struct Command {
  const char* name;
  int (*run)(int, char**);
};

constexpr Command kCommands[] = {
    {"estimate", &rave::cli::run_estimate},         {"eval", &rave::cli::run_eval},
    {"convert", &rave::cli::run_convert},           {"plugins", &rave::cli::run_plugins},
    {"experiment", &rave::cli::run_experiment},     {"odometry", &rave::cli::run_odometry},
    {"plugin-check", &rave::cli::run_plugin_check},
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::fputs(kMainUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  for (const Command& command : kCommands) {
    if (std::strcmp(argv[1], command.name) != 0) continue;
    try {
      return command.run(argc, argv);
    } catch (const rave::cli::UsageError& e) {
      std::fprintf(stderr, "rave %s: %s (see rave %s --help)\n", command.name, e.what(),
                   command.name);
      return 2;
    } catch (const rave::InputError& e) {
      std::fprintf(stderr, "rave %s: error: %s\n", command.name, e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rave %s: internal error: %s\n", command.name, e.what());
      return 3;
    }
  }
  std::fprintf(stderr, "rave: unknown command '%s'\n\n%s", argv[1], kMainUsage);
  return 2;
}

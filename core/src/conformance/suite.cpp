// The library checks and the order of the whole run (rave/conformance/suite.hpp).
#include "rave/conformance/suite.hpp"

#include <optional>
#include <set>

#include "isolation.hpp"
#include "rave/loader.hpp"

namespace rave::conformance {

namespace {

CheckResult named(std::string name, CheckResult result) {
  result.name = std::move(name);
  return result;
}

CheckResult passed(std::string name, std::string detail = {}) {
  return {std::move(name), true, std::move(detail)};
}

CheckResult failed(std::string name, std::string detail) {
  return {std::move(name), false, std::move(detail)};
}

// The error of a PluginError without the library's name, which the report already shows.
std::string without_prefix(const std::string& message, const std::filesystem::path& library) {
  const std::string prefix = library.string() + ": ";
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
}

CheckResult abi_version_check(rave_plugin_entry_fn entry, const Options& options) {
  return run_isolated(
      [&] {
        const rave_library* table = entry();
        if (table == nullptr) return failed({}, RAVE_PLUGIN_ENTRY_SYMBOL "() returned NULL");
        if (std::string problem = abi_version_problem(table->abi_version); !problem.empty()) {
          return failed({}, problem);
        }
        if (entry() != table) {
          return failed({}, "a second call returned another table (expected one static table)");
        }
        return passed({}, "ABI " + version_string(table->abi_version) + ", host " +
                              version_string(host_abi_version()));
      },
      options);
}

CheckResult library_table_check(rave_plugin_entry_fn entry, const Options& options) {
  return run_isolated(
      [&] {
        const rave_library* table = entry();
        if (std::string problem = library_table_problem(*table); !problem.empty()) {
          return failed({}, problem);
        }
        if (table->plugin_count == 0) return failed({}, "the library lists no plugins");
        std::set<std::string> ids;
        for (uint32_t i = 0; i < table->plugin_count; ++i) {
          const char* id = library_plugin(*table, i).id;
          if (!is_valid_plugin_id(id)) {
            return failed({}, "plugin " + std::to_string(i) + " has no valid id");
          }
          if (!ids.insert(id).second)
            return failed({}, "duplicate plugin id '" + std::string(id) + "'");
        }
        return passed({}, std::to_string(table->plugin_count) + " plugin(s)");
      },
      options);
}

}  // namespace

bool CheckedLibrary::passed() const { return failures(results) == 0; }

int failures(const std::vector<CheckResult>& results) {
  int count = 0;
  for (const CheckResult& r : results) count += r.pass ? 0 : 1;
  return count;
}

CheckedLibrary check_library_table(const std::filesystem::path& library, const Options& options,
                                   const ResultCallback& on_result) {
  CheckedLibrary checked;
  auto report = [&](CheckResult r) {
    checked.results.push_back(r);
    if (on_result) on_result(checked.results.back());
    return r.pass;
  };
  std::optional<PluginLibrary> opened;
  try {
    opened.emplace(library);
  } catch (const PluginError& e) {
    report(failed("load", without_prefix(e.what(), library)));
    return checked;
  }
  report(passed("load"));
  rave_plugin_entry_fn entry = nullptr;
  try {
    entry = opened->entry();
  } catch (const PluginError& e) {
    report(failed("entry-symbol", without_prefix(e.what(), library)));
    return checked;
  }
  report(passed("entry-symbol"));
  if (!report(named("abi-version", abi_version_check(entry, options)))) return checked;
  if (!report(named("library-table", library_table_check(entry, options)))) return checked;
  // Kept loaded until exit: the caller holds descriptors into it, and a plugin's static
  // destructors run after the caller's.
  opened->release();
  const rave_library* table = entry();
  for (uint32_t i = 0; i < table->plugin_count; ++i) {
    checked.plugins.push_back(&library_plugin(*table, i));
  }
  return checked;
}

std::vector<CheckResult> check_plugin(const rave_plugin_descriptor& plugin, const Options& options,
                                      const ResultCallback& on_result) {
  std::vector<CheckResult> results;
  for (const std::string& check : plugin_check_names()) {
    results.push_back(run_plugin_check(plugin, check, options));
    if (on_result) on_result(results.back());
    // Without a sound descriptor and instance table the other checks cannot be trusted.
    const bool gate = check == "descriptor" || check == "create-destroy";
    if (gate && !results.back().pass) break;
  }
  return results;
}

std::vector<CheckResult> check_library(const std::filesystem::path& library, const Options& options,
                                       const ResultCallback& on_result) {
  CheckedLibrary checked = check_library_table(library, options, on_result);
  std::vector<CheckResult> results = std::move(checked.results);
  for (const rave_plugin_descriptor* plugin : checked.plugins) {
    for (CheckResult& r : check_plugin(*plugin, options, on_result))
      results.push_back(std::move(r));
  }
  return results;
}

}  // namespace rave::conformance

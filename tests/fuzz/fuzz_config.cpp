// Fuzzes the TOML configuration loader (rave::parse_config): any text must end in a Config or a
// rave::InputError naming the problem, never a crash or another exception.
#include <cstdint>
#include <string>

#include "rave/config.hpp"
#include "rave/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const rave::Config config = rave::parse_config(text, "fuzz.toml");
    // Loaded configs respect the documented ranges.
    const rave::PipelineOptions& p = config.pipeline;
    if (p.dimensions != 0 && p.dimensions != 2 && p.dimensions != 3) __builtin_trap();
    if (p.filter.window < 1 && p.filter.enabled) __builtin_trap();
    // Not checked: an empty `plugin = ""` is accepted here and refused only when the loader
    // looks the id up (found by this fuzzer; see the report).
  } catch (const rave::InputError&) {
  }
  return 0;
}

#include "option_defaults.hpp"

#include <stdexcept>
#include <string>

#include "rave/config/toml_table.hpp"
#include "rave/error.hpp"

namespace rave::conformance {

PluginOption option_default(const rave_option_info& o) {
  PluginOption e;
  e.key = o.key;
  TomlScalar value;
  try {
    value = parse_toml_scalar(o.default_value, "option '" + e.key + "': default");
  } catch (const InputError& error) {
    throw std::runtime_error(error.what());
  }
  e.type = value.type;
  e.int_value = value.int_value;
  e.double_value = value.double_value;
  e.string_value = value.string_value;
  const bool matches =
      e.type == o.type || (o.type == RAVE_VALUE_DOUBLE && e.type == RAVE_VALUE_INT);
  if (!matches) {
    throw std::runtime_error("option '" + e.key + "': default " + o.default_value +
                             " does not have the declared type " + std::to_string(o.type));
  }
  return e;
}

}  // namespace rave::conformance

#include "option_defaults.hpp"

#include <stdexcept>
#include <string>
#include <toml++/toml.h>

namespace rave::conformance {

PluginOption option_default(const rave_option_info& o) {
  PluginOption e;
  e.key = o.key;
  toml::table t;
  try {
    t = toml::parse(std::string("value = ") + o.default_value);
  } catch (const toml::parse_error& error) {
    throw std::runtime_error("option '" + e.key + "': default " + o.default_value +
                             " is not a TOML value: " + std::string(error.description()));
  }
  const toml::node& n = *t.get("value");
  if (n.is_boolean()) {
    e.type = RAVE_VALUE_BOOL;
    e.int_value = n.as_boolean()->get() ? 1 : 0;
  } else if (n.is_integer()) {
    e.type = RAVE_VALUE_INT;
    e.int_value = n.as_integer()->get();
  } else if (n.is_floating_point()) {
    e.type = RAVE_VALUE_DOUBLE;
    e.double_value = n.as_floating_point()->get();
  } else if (n.is_string()) {
    e.type = RAVE_VALUE_STRING;
    e.string_value = n.as_string()->get();
  } else {
    throw std::runtime_error("option '" + e.key + "': default " + o.default_value +
                             " is not a boolean, number or string");
  }
  const bool matches = e.type == o.type || (o.type == RAVE_VALUE_DOUBLE && e.type == RAVE_VALUE_INT);
  if (!matches) {
    throw std::runtime_error("option '" + e.key + "': default " + o.default_value +
                             " does not have the declared type " + std::to_string(o.type));
  }
  return e;
}

}  // namespace rave::conformance

// A plugin's listed option defaults (TOML text in rave_option_info) as the config entries the
// host would pass for them.
#pragma once

#include "rave/config.hpp"
#include "rave/plugin.h"

namespace rave::conformance {

// The default parsed as TOML, typed as the host passes it (an integer literal for a double
// option stays an integer). Throws std::runtime_error naming the option when the text is not a
// TOML value or not of the declared type.
PluginOption option_default(const rave_option_info& option);

}  // namespace rave::conformance

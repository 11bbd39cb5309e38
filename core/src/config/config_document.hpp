// The config reader on a parsed document, for the experiment's [[sweep]], which sets keys in a
// config's document before reading it (keys it adds have no line in the file). Private to
// rave_core: no toml++ type crosses rave/config.hpp.
#pragma once

#include <toml++/toml.h>

#include <filesystem>

#include "rave/config.hpp"

namespace rave {

Config config_from_toml(const toml::table& document, const std::filesystem::path& name);

}  // namespace rave

// rave/plugins/abi_text.hpp - the host's one spelling of ABI values in messages: versions,
// statuses, kinds, and the rule for a plugin id. The loader, the pipeline, the conformance suite
// and the command-line tools all print these, so a user reads the same words everywhere.
#pragma once

#include <string>

#include "rave/plugin.h"

namespace rave {

// "1.0.0".
std::string version_string(const rave_version& version);

// The ABI this host was built with (RAVE_ABI_VERSION_*).
rave_version host_abi_version();

// A plugin id as plugin.h defines it: non-empty, [a-z0-9_]+. False for NULL.
bool is_valid_plugin_id(const char* id);

// "too few detections", "invalid data", ...; "unknown status N" for a code plugin.h does not
// define. The pipeline writes it into a failed scan's reason, so the words are part of the output.
// (Named apart from status_name(EstimateStatus), the status of a scan's estimate.)
std::string plugin_status_name(rave_status status);

// "rejector", "solver" or "unknown".
const char* kind_name(rave_plugin_kind kind);

}  // namespace rave

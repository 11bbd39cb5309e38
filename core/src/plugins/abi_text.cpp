#include "rave/plugins/abi_text.hpp"

namespace rave {

std::string version_string(const rave_version& version) {
  return std::to_string(version.major) + "." + std::to_string(version.minor) + "." +
         std::to_string(version.patch);
}

rave_version host_abi_version() {
  return {RAVE_ABI_VERSION_MAJOR, RAVE_ABI_VERSION_MINOR, RAVE_ABI_VERSION_PATCH};
}

bool is_valid_plugin_id(const char* id) {
  if (id == nullptr || *id == '\0') return false;
  for (const char* c = id; *c != '\0'; ++c) {
    if (!((*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || *c == '_')) return false;
  }
  return true;
}

std::string plugin_status_name(rave_status status) {
  switch (status) {
    case RAVE_STATUS_OK:
      return "ok";
    case RAVE_STATUS_INVALID_ARGUMENT:
      return "invalid argument";
    case RAVE_STATUS_INVALID_CONFIG:
      return "invalid configuration";
    case RAVE_STATUS_TOO_FEW_DETECTIONS:
      return "too few detections";
    case RAVE_STATUS_DEGENERATE:
      return "degenerate geometry";
    case RAVE_STATUS_INVALID_DATA:
      return "invalid data";
    case RAVE_STATUS_NOT_CONVERGED:
      return "not converged";
    case RAVE_STATUS_INTERNAL_ERROR:
      return "internal error";
    default:
      return "unknown status " + std::to_string(status);
  }
}

const char* kind_name(rave_plugin_kind kind) {
  switch (kind) {
    case RAVE_PLUGIN_KIND_OUTLIER_REJECTOR:
      return "rejector";
    case RAVE_PLUGIN_KIND_SOLVER:
      return "solver";
    default:
      return "unknown";
  }
}

}  // namespace rave

// The motion layer's checks of an option that must be a finite number > 0, or >= 0 (the body
// filter, the filter fusion, the heading aid and the scan registration validate with them).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace rave::motion::detail {

// Throws std::invalid_argument "<module>: <field>: expected a finite number > 0, found <value>".
inline void require_positive(const char* module, const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(module) + ": " + field +
                                ": expected a finite number > 0, found " + std::to_string(value));
  }
}

// Throws std::invalid_argument "<module>: <field>: expected a finite number >= 0<note>, found
// <value>"; `note` says what 0 means (" (0: off)"), when it means something.
inline void require_non_negative(const char* module, const char* field, double value,
                                 const char* note = "") {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(module) + ": " + field +
                                ": expected a finite number >= 0" + note + ", found " +
                                std::to_string(value));
  }
}

}  // namespace rave::motion::detail

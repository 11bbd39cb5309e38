// The motion layer's check of an option that must be a finite number > 0 (the body filter, the
// heading aid and the scan registration validate their options with it).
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

}  // namespace rave::motion::detail

// rave/error.hpp - errors a user can cause.
//
// Everything a user can get wrong (a file, a config key, a plugin) is reported by throwing
// InputError with a message that names the file and line or key, what was expected and what was
// found. The CLI prints the message and exits non-zero. Internal invariants use assert().
#pragma once

#include <stdexcept>
#include <string>

namespace rave {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rave

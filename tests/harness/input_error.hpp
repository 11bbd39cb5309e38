// The message a test expects from rave's input checks: what the rave::InputError says.
#pragma once

#include <string>

#include "rave/error.hpp"

namespace rave::test {

// The message of the rave::InputError that `read()` throws, or `none` when it throws nothing.
template <class F>
std::string input_error_of(F&& read, const std::string& none = "") {
  try {
    read();
  } catch (const rave::InputError& e) {
    return e.what();
  }
  return none;
}

}  // namespace rave::test

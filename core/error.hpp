// Errors soadyn reports. Every message says what is wrong and where
// (file and line, link or joint name, row and column, argument and shape).
#pragma once

#include <stdexcept>
#include <string>

namespace soadyn {

// A model that cannot describe a physical serial chain.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Arguments or data of the wrong shape or with non-finite values.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Dynamics that cannot be computed for this state (e.g. a singular D(k)).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace soadyn

// The base of every error hrisim reports to its user.
#pragma once

#include <stdexcept>

namespace hrisim {

/// An error a user can act on: bad input (a file, an argument, a sample) or a resource that fails
/// (an output folder, DDS, a video). what() names the field or the resource and what is wrong.
/// Each module derives its own (control::ModelError, hri::ScenarioError, app::ArgumentError, ...).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hrisim

// The error thrown at an API boundary for bad input: a broken file, a missing camera, a bad field.
// Its message is a sentence for a studio operator and names the file, camera, frame or field.
#pragma once

#include <stdexcept>
#include <string>

namespace hullcap {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace hullcap

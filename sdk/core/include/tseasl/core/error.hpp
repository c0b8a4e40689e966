#pragma once
// The exception type of the SDK's core. Core functions throw it for bad input (a malformed map
// file, an invalid parameter); plugin entry points catch it and turn it into a Status.

#include <stdexcept>
#include <string>

namespace tseasl {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tseasl

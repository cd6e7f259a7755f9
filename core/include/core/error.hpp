#pragma once
// Error types shared by every wing. The command-line program maps InputError to exit code 1
// and UsageError to exit code 2; everything else is an internal failure (also exit code 1).
#include <stdexcept>
#include <string>

namespace thermomap {

// Something the program was given is wrong: a file, a field, a setting, a device name.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The command line itself is wrong (unknown flag, missing argument).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace thermomap

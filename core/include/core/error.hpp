#pragma once
// Error types shared by every wing. The command-line program maps InputError to exit code 1
// and UsageError to exit code 2; everything else is an internal failure (also exit code 1).
#include <sstream>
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

// A value as error messages quote it (std::ostream's default: 6 significant digits).
inline std::string numberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace thermomap

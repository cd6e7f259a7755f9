#pragma once
// Outputs appear whole or not at all: write to "<path>.tmp", then rename over <path>.
#include <functional>
#include <iosfwd>
#include <string>

namespace thermomap {

// Opens <path>.tmp (binary), calls write, checks the stream, renames. Throws InputError naming
// the path when it cannot be written.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace thermomap

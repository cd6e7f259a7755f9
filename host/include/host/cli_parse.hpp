#pragma once
// Parsing of option values shared by the commands ("1,2,3" lists).
#include <string>
#include <vector>

namespace thermomap::host {

// "0.01,0.99" -> {0.01, 0.99}. Throws UsageError naming the option and the bad item; with
// `count` > 0 the list must have exactly that many numbers.
std::vector<double> parseNumbers(const std::string& text, const std::string& option, std::size_t count = 0);

}  // namespace thermomap::host

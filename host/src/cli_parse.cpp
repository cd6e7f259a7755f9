#include "host/cli_parse.hpp"

#include <sstream>

#include "core/error.hpp"

namespace thermomap::host {

std::vector<double> parseNumbers(const std::string& text, const std::string& option, std::size_t count) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (item.find_first_not_of(' ', used) != std::string::npos) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError(option + ": '" + item + "' in '" + text + "' is not a number");
    }
  }
  if (count > 0 && out.size() != count)
    throw UsageError(option + ": '" + text + "' needs " + std::to_string(count) + " comma-separated numbers");
  return out;
}

}  // namespace thermomap::host

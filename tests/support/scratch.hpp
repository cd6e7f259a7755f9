#pragma once
// A file name in this test process's own scratch folder (temp/thermomap_<suite>_<pid>/, created).
#include <filesystem>
#include <string>
#include <unistd.h>

namespace thermomap::test {

inline std::filesystem::path scratchFile(const std::string& suite, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("thermomap_" + suite + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

}  // namespace thermomap::test

#pragma once
// The published calibration of the real LiDAR scan and photo in ../shared/data/lidar_camera_pair:
// calib.txt holds "K: 9 numbers", "D: k1 k2 p1 p2" and "T: 3x4 LiDAR to camera", row-major.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace thermomap::test {

// Key (without its colon) -> numbers; throws std::runtime_error unless K, D and T are complete.
inline std::map<std::string, std::vector<double>> readPairCalib(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::map<std::string, std::vector<double>> v;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    double x;
    while (ls >> x) v[key.substr(0, key.size() - 1)].push_back(x);
  }
  if (v["K"].size() != 9u || v["D"].size() != 4u || v["T"].size() != 12u)
    throw std::runtime_error(file.string() + ": expected K (9), D (4) and T (12 numbers)");
  return v;
}

}  // namespace thermomap::test

#pragma once
// Writes a simulated sequence as a real rig would record it, with the truth beside it:
//   sequence.bag           IMU, PointCloud2, RGB and thermal Image + CameraInfo: a ROS1 bag,
//   (sequence.mcap,        or with BagFormat::mcap an MCAP file of CDR messages,
//    sequence/)            or with BagFormat::sqlite3 a rosbag2 SQLite3 bag directory
//   rig.yaml               the true calibration (drivers/rig_yaml.hpp)
//   groundtruth.tum        T_W_I at the IMU rate: "stamp tx ty tz qx qy qz qw" (stamp in s)
//   scene.ply              the scene mesh in W: x y z temperature red green blue, vertex_indices
//   anomalies_truth.json   planted anomalies in W (id, kind, centre, extent, temperature)
//   emissivity_zones.yaml  the scene's materials as emissivity zones in W (scene_zones.hpp)
// Every file (the bag directory too) is written to <name>.tmp and renamed when complete.
#include <functional>
#include <string>

#include "drivers/bag_format.hpp"
#include "drivers/sim/simulator.hpp"

namespace thermomap::drivers::sim {

// Called with the fraction done (0..1) and a short note, for progress output.
using Progress = std::function<void(double fraction, const std::string& note)>;

void writeSequence(const Simulator& sim, const std::string& directory, const Progress& progress = {},
                   BagFormat format = BagFormat::ros1);

// The bag's name in a sequence folder: "sequence.bag", "sequence.mcap" or "sequence" (rosbag2).
std::string sequenceBagName(BagFormat format);
// The bag of the sequence folder `directory`: the first of sequence.bag, sequence.mcap and
// sequence/ that is there; "" when none is.
std::string findSequenceBag(const std::string& directory);

void writeBag(const Simulator& sim, const std::string& path, BagFormat format = BagFormat::ros1,
              const Progress& progress = {});
void writeGroundTruthTum(const Simulator& sim, const std::string& path);
void writeScenePly(const Simulator& sim, const std::string& path);
void writeAnomaliesJson(const Simulator& sim, const std::string& path);

}  // namespace thermomap::drivers::sim

#pragma once
// A structural check of a ROS1 bag (format 2.0) before rosbag_storage reads it: rosbag trusts
// the lengths and offsets in the file and reads past its buffers on a corrupt bag. This walks
// every record, decompresses every chunk, and checks that every length stays inside its record
// and every index entry points at a record of its chunk. Throws InputError naming the path.
#include <string>

namespace thermomap::drivers::ros {

void checkBagStructure(const std::string& path);

}  // namespace thermomap::drivers::ros

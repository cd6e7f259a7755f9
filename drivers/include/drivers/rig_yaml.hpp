#pragma once
// Rig YAML: the calibration file the simulator writes and the mapper reads. Intrinsics in
// OpenCV FileStorage form (image_width, image_height, camera_matrix, distortion_coefficients as
// {rows, cols, data}); extrinsics as 4x4 {rows, cols, data} matrices (T_A_B maps B to A); times
// in int64 nanoseconds. Missing keys keep the defaultRig() value; unknown keys are an error.
#include <string>

#include "core/rig.hpp"

namespace thermomap::drivers {

// Throws InputError naming `source` and the field ("rig.yaml: rgb.image_width: ...").
Rig parseRigYaml(const std::string& text, const std::string& source = "rig YAML");
Rig readRigYaml(const std::string& path);

std::string rigToYaml(const Rig& rig);
// Writes to path.tmp and renames, so a reader never sees half a file.
void writeRigYaml(const std::string& path, const Rig& rig);

}  // namespace thermomap::drivers

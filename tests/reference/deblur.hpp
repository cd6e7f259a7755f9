#pragma once
// CPU reference of the colouriser's temperature sample with a kernel (temperatureAt() in
// shaders/voxel_accumulate.glsl; the kernel from gpu/thermal_deblur.hpp): same sums, same order.
#include <vector>

namespace thermomap::reference {

// The sample at pixel (px, py) of T (W x H, row-major); kernel: a quadrant, empty = the pixel.
float temperatureAt(const std::vector<float>& T, int px, int py, int W, int H, const std::vector<float>& kernel);
// temperatureAt() at every pixel: the whole image deblurred.
std::vector<float> deblurImage(const std::vector<float>& T, int W, int H, const std::vector<float>& kernel);

}  // namespace thermomap::reference

#pragma once
// The kernel that undoes a thermal lens' Gaussian blur (the rig's thermal.blur_sigma_px) where
// the colouriser samples temperatures (ColouriseSettings::temperatureKernel). A blurred edge mixes
// the two sides' temperatures over a band that grows with range (a sun-shade line, a roof
// against the sky); the kernel narrows it again.
//
// It is what `iterations` Van Cittert steps f <- f + (g - G*f) from f = g do, a polynomial in G
// and so one fixed kernel: the steps applied to a unit impulse, cut to the radius that holds all
// but 1e-3 of its mass (at most kMaxDeblurRadius) and normalised to unit sum, so flat regions
// keep their temperature. The price is noise: the NETD grows by the kernel's L2 norm (about 4.4x
// for 8 steps at sigma 0.7 px). Only the pixels that are sampled are filtered, not whole images.
#include <vector>

namespace thermomap::gpu {

constexpr int kMaxDeblurRadius = 5;

// The kernel's quadrant: (radius + 1)^2 taps, tap (dx, dy) at |dy| (radius + 1) + |dx|; {1}
// (the pixel alone) without blur or iterations. Throws GpuError for a negative or non-finite
// sigma or negative iterations.
std::vector<float> thermalDeblurKernel(double sigmaPx, int iterations);
// The radius of a quadrant; throws GpuError when its size is no square of 1..kMaxDeblurRadius+1.
int deblurKernelRadius(const std::vector<float>& quadrant);
// The sum over the whole (2 radius + 1)^2 window in float, tap (dx, dy) by rows dy = -r..r, each
// by dx = -r..r: the divisor of a sample whose taps are all valid (close to 1).
float deblurKernelSum(const std::vector<float>& quadrant);

}  // namespace thermomap::gpu

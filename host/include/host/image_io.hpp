#pragma once
// Images from and to files (OpenCV codecs). Reading names the file and what is wrong; writing is
// atomic (temporary file, then rename).
#include <filesystem>

#include "core/image.hpp"

namespace thermomap::host {

// A visible frame: grey -> mono8, colour -> bgr8 (alpha dropped). InputError if unreadable or
// not 8-bit.
Image readVisibleImage(const std::filesystem::path& path);
// A thermal frame: 16-bit -> mono16 (radiometric counts), 8-bit -> mono8 (display values).
// InputError if unreadable or not single-channel.
Image readThermalImage(const std::filesystem::path& path);

// By extension: .png / .jpg for mono8, rgb8, bgr8 and mono16; .tiff / .tif also for Float32.
void writeImage(const std::filesystem::path& path, const Image& image);

}  // namespace thermomap::host

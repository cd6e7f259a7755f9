#include "host/image_io.hpp"

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/atomic_file.hpp"

namespace thermomap::host {

namespace {

cv::Mat load(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such file");
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(path.string() + ": not an image OpenCV can read");
  return m;
}

Image fromMat(const cv::Mat& m, PixelFormat format) {
  Image img(m.cols, m.rows, format);
  for (int y = 0; y < m.rows; ++y) std::memcpy(img.row<std::uint8_t>(y), m.ptr(y), img.stride);
  return img;
}

}  // namespace

Image readVisibleImage(const std::filesystem::path& path) {
  cv::Mat m = load(path);
  if (m.depth() != CV_8U)
    throw InputError(path.string() + ": visible images must have 8 bits per channel");
  if (m.channels() == 1) return fromMat(m, PixelFormat::Gray8);
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  if (m.channels() != 3) throw InputError(path.string() + ": visible images need 1, 3 or 4 channels");
  return fromMat(m, PixelFormat::Bgr8);
}

Image readThermalImage(const std::filesystem::path& path) {
  const cv::Mat m = load(path);
  if (m.channels() != 1)
    throw InputError(path.string() + ": thermal images must be single-channel (got " + std::to_string(m.channels()) +
                     " channels; a colour-mapped picture carries no temperatures)");
  if (m.depth() == CV_16U) return fromMat(m, PixelFormat::Gray16);
  if (m.depth() == CV_8U) return fromMat(m, PixelFormat::Gray8);
  throw InputError(path.string() + ": thermal images must be 8- or 16-bit");
}

void writeImage(const std::filesystem::path& path, const Image& image) {
  int type = CV_8UC1;
  switch (image.format) {
    case PixelFormat::Gray8: case PixelFormat::BayerRggb8: type = CV_8UC1; break;
    case PixelFormat::Gray16: type = CV_16UC1; break;
    case PixelFormat::Rgb8: case PixelFormat::Bgr8: type = CV_8UC3; break;
    case PixelFormat::Float32: type = CV_32FC1; break;
  }
  cv::Mat m(image.height, image.width, type, const_cast<std::uint8_t*>(image.data.data()), image.stride);
  cv::Mat out = m;
  if (image.format == PixelFormat::Rgb8) cv::cvtColor(m, out, cv::COLOR_RGB2BGR);  // OpenCV writes BGR
  std::string ext = path.extension().string();
  std::vector<std::uint8_t> bytes;
  bool encoded = false;
  try {
    encoded = cv::imencode(ext, out, bytes);
  } catch (const cv::Exception&) {
    encoded = false;
  }
  if (!encoded)
    throw InputError(path.string() + ": cannot encode a " + encodingName(image.format) + " image as '" + ext + "'");
  writeFileAtomically(path.string(), [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace thermomap::host

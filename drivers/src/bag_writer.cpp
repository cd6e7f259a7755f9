#include "drivers/bag_writer.hpp"

#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstring>

#include "core/error.hpp"

namespace thermomap::drivers {

struct BagWriter::Impl {
  rosbag::Bag bag;
  std::string path;
  bool open = false;
};

namespace {

ros::Time rosTime(Nanoseconds t) {
  ros::Time r;
  r.fromNSec(static_cast<std::uint64_t>(t));
  return r;
}

std_msgs::Header header(Nanoseconds stamp, const std::string& frameId) {
  std_msgs::Header h;
  h.stamp = rosTime(stamp);
  h.frame_id = frameId;
  return h;
}

sensor_msgs::PointField field(const char* name, std::uint32_t offset, std::uint8_t type) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

}  // namespace

BagWriter::BagWriter(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw InputError(path + ": cannot create bag: " + e.what());
  }
  impl_->open = true;
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() explicitly to see the error
  }
}

void BagWriter::close() {
  if (!impl_ || !impl_->open) return;
  impl_->open = false;
  impl_->bag.close();
}

void BagWriter::writeImu(const std::string& topic, const std::string& frameId, const ImuSample& s) {
  sensor_msgs::Imu m;
  m.header = header(s.stamp, frameId);
  m.orientation_covariance[0] = -1;  // no orientation estimate, per the message's convention
  m.angular_velocity.x = s.gyro.x();
  m.angular_velocity.y = s.gyro.y();
  m.angular_velocity.z = s.gyro.z();
  m.linear_acceleration.x = s.accel.x();
  m.linear_acceleration.y = s.accel.y();
  m.linear_acceleration.z = s.accel.z();
  impl_->bag.write(topic, m.header.stamp, m);
}

void BagWriter::writePointCloud(const std::string& topic, const std::string& frameId, const PointCloud& c) {
  using PF = sensor_msgs::PointField;
  const bool rings = !c.ring.empty();
  sensor_msgs::PointCloud2 m;
  m.header = header(c.stamp, frameId);
  m.height = 1;
  m.width = static_cast<std::uint32_t>(c.size());
  m.fields = {field("x", 0, PF::FLOAT32), field("y", 4, PF::FLOAT32), field("z", 8, PF::FLOAT32),
              field("intensity", 12, PF::FLOAT32), field("t", 16, PF::UINT32)};
  if (rings) m.fields.push_back(field("ring", 20, PF::UINT16));
  m.is_bigendian = false;
  m.point_step = rings ? 24 : 20;
  m.row_step = m.point_step * m.width;
  m.is_dense = true;
  m.data.assign(static_cast<std::size_t>(m.row_step), 0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::uint8_t* p = m.data.data() + i * m.point_step;
    std::memcpy(p, c.points[i].data(), 12);
    std::memcpy(p + 12, &c.intensity[i], 4);
    std::memcpy(p + 16, &c.timeOffset[i], 4);
    if (rings) std::memcpy(p + 20, &c.ring[i], 2);
  }
  impl_->bag.write(topic, m.header.stamp, m);
}

void BagWriter::writeImage(const std::string& topic, const std::string& frameId, const Image& image) {
  sensor_msgs::Image m;
  m.header = header(image.stamp, frameId);
  m.width = static_cast<std::uint32_t>(image.width);
  m.height = static_cast<std::uint32_t>(image.height);
  m.encoding = encodingName(image.format);
  m.is_bigendian = 0;
  m.step = static_cast<std::uint32_t>(image.width * static_cast<int>(bytesPerPixel(image.format)));
  m.data.resize(static_cast<std::size_t>(m.step) * m.height);
  for (int y = 0; y < image.height; ++y)
    std::memcpy(m.data.data() + static_cast<std::size_t>(y) * m.step, image.row<std::uint8_t>(y), m.step);
  impl_->bag.write(topic, m.header.stamp, m);
}

void BagWriter::writeCameraInfo(const std::string& topic, const std::string& frameId, Nanoseconds stamp,
                                const CameraModel& c) {
  sensor_msgs::CameraInfo m;
  m.header = header(stamp, frameId);
  m.width = static_cast<std::uint32_t>(c.width);
  m.height = static_cast<std::uint32_t>(c.height);
  m.distortion_model = "plumb_bob";
  m.D = {c.k1, c.k2, c.p1, c.p2, c.k3};
  m.K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  m.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.P = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
  impl_->bag.write(topic, m.header.stamp, m);
}

}  // namespace thermomap::drivers

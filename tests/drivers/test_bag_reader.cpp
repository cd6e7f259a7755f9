// BagReader: what BagWriter and the simulator write comes back bit for bit, and an independent
// reader (Debian's python3-rosbag) sees the same messages.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "drivers/bag_reader.hpp"
#include "drivers/bag_writer.hpp"
#include "drivers/pointcloud2.hpp"
#include "drivers/sim/recorder.hpp"
#include "drivers/sim/simulator.hpp"
#include "drivers/sim_fixture.hpp"
#include "support/run_command.hpp"

using namespace thermomap;
using namespace thermomap::drivers;
namespace fs = std::filesystem;

namespace {

fs::path tempPath(const std::string& name) {
  return fs::temp_directory_path() / ("thermomap_bag_reader_" + std::to_string(::getpid()) + "_" + name);
}

std::string run(const std::string& command) { return test::runCommand(command); }

std::vector<SensorMessage> readAll(BagReader& bag, const std::vector<std::string>& topics = {}) {
  std::vector<SensorMessage> out;
  bag.play(topics, [&](const SensorMessage& m) {
    out.push_back(m);
    return true;
  });
  return out;
}

PointCloud testCloud(Nanoseconds stamp, bool rings, int n) {
  PointCloud c;
  c.stamp = stamp;
  for (int i = 0; i < n; ++i) {
    c.points.emplace_back(0.1f * static_cast<float>(i) + 1.0f, -0.37f * static_cast<float>(i), 1e-3f * static_cast<float>(i * i));
    c.intensity.push_back(static_cast<float>(i % 17) * 3.25f);
    c.timeOffset.push_back(static_cast<std::uint32_t>(i) * 100'003u);
    if (rings) c.ring.push_back(static_cast<std::uint16_t>(i % 32));
  }
  return c;
}

Image testImage(int w, int h, PixelFormat f, Nanoseconds stamp) {
  Image im(w, h, f, stamp);
  for (std::size_t i = 0; i < im.data.size(); ++i) im.data[i] = static_cast<std::uint8_t>((i * 7919u) >> 3);
  return im;
}

void expectSameCloud(const PointCloud& a, const PointCloud& b) {
  EXPECT_EQ(a.stamp, b.stamp);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.timeOffset, b.timeOffset);
  EXPECT_EQ(a.ring, b.ring);
}

void expectSameImage(const Image& a, const Image& b) {
  EXPECT_EQ(a.stamp, b.stamp);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.format, b.format);
  ASSERT_EQ(a.stride, b.stride);
  EXPECT_TRUE(a.data == b.data);
}

}  // namespace

TEST(BagReader, RoundTripOfEveryWrittenTypeIsBitExact) {
  const fs::path path = tempPath("roundtrip.bag");
  const Nanoseconds t0 = 1'700'000'123'456'789LL;
  ImuSample imu{t0, {0.1, -0.25, 3.0e-7}, {0.01, 9.80665, -1.0 / 3.0}};
  const PointCloud ringed = testCloud(t0 + 1000, true, 1000), unringed = testCloud(t0 + 2000, false, 77);
  const Image mono16 = testImage(64, 48, PixelFormat::Gray16, t0 + 3000);
  const Image bayer = testImage(80, 60, PixelFormat::BayerRggb8, t0 + 4000);
  const Image rgb = testImage(33, 21, PixelFormat::Rgb8, t0 + 5000);
  CameraModel cam;
  cam.width = 640;
  cam.height = 512;
  cam.fx = 512.25;
  cam.fy = 511.75;
  cam.cx = 319.5;
  cam.cy = 255.125;
  cam.k1 = -0.21;
  cam.k2 = 0.043;
  cam.p1 = 1e-4;
  cam.p2 = -2e-4;
  cam.k3 = 0.001;
  {
    BagWriter w(path.string());
    w.writeImu("/imu", "imu", imu);
    w.writePointCloud("/points", "lidar", ringed);
    w.writePointCloud("/points2", "lidar", unringed);
    w.writeImage("/thermal", "thermal", mono16);
    w.writeImage("/rgb", "rgb", bayer);
    w.writeImage("/rgb8", "rgb", rgb);
    w.writeCameraInfo("/thermal_info", "thermal", t0 + 3000, cam);
    w.close();
  }
  BagReader bag(path.string());
  // Messages of equal time may come in either order: look them up by topic.
  std::map<std::string, SensorMessage> all;
  for (const SensorMessage& m : readAll(bag)) EXPECT_TRUE(all.emplace(m.topic, m).second) << m.topic;
  ASSERT_EQ(all.size(), 7u);
  EXPECT_TRUE(bag.skipped().empty());
  EXPECT_TRUE(bag.warnings().empty());
  const auto& i = std::get<ImuSample>(all["/imu"].data);
  EXPECT_EQ(i.stamp, imu.stamp);
  EXPECT_EQ(i.gyro, imu.gyro);
  EXPECT_EQ(i.accel, imu.accel);
  expectSameCloud(std::get<PointCloud>(all["/points"].data), ringed);
  expectSameCloud(std::get<PointCloud>(all["/points2"].data), unringed);
  expectSameImage(std::get<Image>(all["/thermal"].data), mono16);
  expectSameImage(std::get<Image>(all["/rgb"].data), bayer);
  expectSameImage(std::get<Image>(all["/rgb8"].data), rgb);
  const auto& info = std::get<CameraInfo>(all["/thermal_info"].data);
  EXPECT_EQ(info.stamp, t0 + 3000);
  for (auto [a, b] : {std::pair{info.model.fx, cam.fx}, {info.model.fy, cam.fy}, {info.model.cx, cam.cx},
                      {info.model.cy, cam.cy}, {info.model.k1, cam.k1}, {info.model.k2, cam.k2},
                      {info.model.p1, cam.p1}, {info.model.p2, cam.p2}, {info.model.k3, cam.k3}})
    EXPECT_EQ(a, b);
  EXPECT_EQ(info.model.width, 640);
  EXPECT_EQ(info.model.height, 512);

  // Topic selection, the topic table, and the error for a missing topic.
  EXPECT_EQ(readAll(bag, {"/points2", "/imu"}).size(), 2u);
  const std::vector<BagTopic> topics = bag.topics();
  ASSERT_EQ(topics.size(), 7u);
  EXPECT_EQ(topics[0].name, "/imu");
  EXPECT_EQ(topics[0].type, "sensor_msgs/Imu");
  EXPECT_EQ(topics[0].count, 1u);
  EXPECT_EQ(topics[0].first, t0);
  try {
    bag.requireTopic("/velodyne_points");
    FAIL() << "no error for a missing topic";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/velodyne_points"), std::string::npos) << what;
    EXPECT_NE(what.find("/thermal_info (sensor_msgs/CameraInfo)"), std::string::npos) << what;
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
  }
  EXPECT_THROW(readAll(bag, {"/nope"}), InputError);
  fs::remove(path);
}

class SimulatedBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim_ = new sim::Simulator(test::noiseFreeOptions("plaza", LidarModel::Spinning32, 0.35));
    path_ = tempPath("sim.bag");
    sim::writeBag(*sim_, path_.string());
  }
  static void TearDownTestSuite() {
    delete sim_;
    fs::remove(path_);
  }
  static sim::Simulator* sim_;
  static fs::path path_;
};
sim::Simulator* SimulatedBag::sim_ = nullptr;
fs::path SimulatedBag::path_;

TEST_F(SimulatedBag, ReadsBackWhatTheSimulatorRecorded) {
  BagReader bag(path_.string());
  const Rig& rig = sim_->rig();
  std::size_t imu = 0;
  int scans = 0, rgb = 0, thermal = 0, infos = 0;
  Nanoseconds last = 0;
  bag.play({}, [&](const SensorMessage& m) {
    EXPECT_GE(stampOf(m), last) << m.topic;  // the simulator records in stamp order
    last = stampOf(m);
    if (m.topic == rig.imu.topic) {
      const ImuSample& s = std::get<ImuSample>(m.data);
      const ImuSample& truth = sim_->imu()[imu++];
      EXPECT_EQ(s.stamp, truth.stamp);
      EXPECT_EQ(s.gyro, truth.gyro);
      EXPECT_EQ(s.accel, truth.accel);
    } else if (m.topic == rig.lidar.topic) {
      expectSameCloud(std::get<PointCloud>(m.data), sim_->lidarScan(scans++));
    } else if (m.topic == rig.rgb.imageTopic) {
      expectSameImage(std::get<Image>(m.data), sim_->rgbFrame(rgb++));
    } else if (m.topic == rig.thermal.imageTopic) {
      expectSameImage(std::get<Image>(m.data), sim_->thermalFrame(thermal++));
    } else if (m.topic == rig.rgb.infoTopic || m.topic == rig.thermal.infoTopic) {
      const CameraModel& c = std::get<CameraInfo>(m.data).model;
      const CameraModel& truth = m.topic == rig.rgb.infoTopic ? rig.rgb.model : rig.thermal.model;
      EXPECT_EQ(c.fx, truth.fx);
      EXPECT_EQ(c.k1, truth.k1);
      EXPECT_EQ(c.width, truth.width);
      ++infos;
    } else {
      ADD_FAILURE() << "unexpected topic " << m.topic;
    }
    return true;
  });
  EXPECT_EQ(imu, sim_->imu().size());
  EXPECT_EQ(scans, sim_->frameCount(sim::Sensor::Lidar));
  EXPECT_EQ(rgb, sim_->frameCount(sim::Sensor::Rgb));
  EXPECT_EQ(thermal, sim_->frameCount(sim::Sensor::Thermal));
  EXPECT_EQ(infos, rgb + thermal);
  EXPECT_GT(scans, 2);
  EXPECT_TRUE(bag.skipped().empty());
}

TEST_F(SimulatedBag, AgreesWithPythonRosbagMessageByMessage) {
  std::istringstream lines(run("/usr/bin/python3 " THERMOMAP_BAG_DUMP " " + path_.string()));
  BagReader bag(path_.string());
  // Readers may order messages of equal time differently: compare each topic in its own order.
  std::map<std::string, std::vector<SensorMessage>> ours;
  std::size_t total = 0;
  for (const SensorMessage& m : readAll(bag)) {
    ours[m.topic].push_back(m);
    ++total;
  }
  std::map<std::string, std::size_t> next;
  std::size_t k = 0;
  for (std::string line; std::getline(lines, line); ++k) {
    const nlohmann::json py = nlohmann::json::parse(line);
    const std::string topic = py["topic"];
    const std::size_t index = next[topic]++;
    ASSERT_LT(index, ours[topic].size()) << topic;
    const SensorMessage& m = ours[topic][index];
    EXPECT_EQ(py["stamp"].get<Nanoseconds>(), stampOf(m)) << m.topic;
    if (const auto* c = std::get_if<PointCloud>(&m.data)) {
      double sx = 0, sy = 0, sz = 0, si = 0, st = 0, sr = 0;
      for (std::size_t i = 0; i < c->size(); ++i) {
        sx += static_cast<double>(c->points[i].x());
        sy += static_cast<double>(c->points[i].y());
        sz += static_cast<double>(c->points[i].z());
        si += static_cast<double>(c->intensity[i]);
        st += static_cast<double>(c->timeOffset[i]);
        if (!c->ring.empty()) sr += c->ring[i];
      }
      EXPECT_EQ(py["points"].get<std::size_t>(), c->size());
      const nlohmann::json& s = py["sums"];
      EXPECT_EQ(s["x"].get<double>(), sx);
      EXPECT_EQ(s["y"].get<double>(), sy);
      EXPECT_EQ(s["z"].get<double>(), sz);
      EXPECT_EQ(s["intensity"].get<double>(), si);
      EXPECT_EQ(s["t"].get<double>(), st);
      EXPECT_EQ(s["ring"].get<double>(), sr);
    } else if (const auto* s = std::get_if<ImuSample>(&m.data)) {
      EXPECT_EQ(py["values"], (std::vector<double>{s->gyro.x(), s->gyro.y(), s->gyro.z(), s->accel.x(), s->accel.y(),
                                                   s->accel.z()}));
    } else if (const auto* im = std::get_if<Image>(&m.data)) {
      EXPECT_EQ(py["width"].get<int>(), im->width);
      EXPECT_EQ(py["height"].get<int>(), im->height);
      EXPECT_EQ(py["encoding"].get<std::string>(), encodingName(im->format));
      const auto crc = crc32(0L, im->data.data(), static_cast<uInt>(im->data.size()));
      EXPECT_EQ(py["crc32"].get<unsigned long>(), crc);
    } else if (const auto* info = std::get_if<CameraInfo>(&m.data)) {
      EXPECT_EQ(py["K"][0].get<double>(), info->model.fx);
      EXPECT_EQ(py["K"][5].get<double>(), info->model.cy);
      EXPECT_EQ(py["D"][4].get<double>(), info->model.k3);
    }
  }
  EXPECT_EQ(k, total);
  EXPECT_GT(k, 50u);
}

TEST(BagReader, MissingOrNonBagFilesAreOneClearError) {
  try {
    BagReader bag("/nonexistent/x.bag");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.bag"), std::string::npos);
  }
  const fs::path junk = tempPath("junk.bag");
  {
    std::FILE* f = std::fopen(junk.c_str(), "wb");
    std::fputs("this is not a bag\n", f);
    std::fclose(f);
  }
  EXPECT_THROW(BagReader{junk.string()}, InputError);
  fs::remove(junk);
}

TEST(PointCloud2, FieldTableDecodingAndDegenerateLayouts) {
  PointCloud2Layout layout;
  layout.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"t", 12, 6, 1}};
  layout.pointStep = 16;
  layout.width = 2;
  layout.height = 1;
  layout.rowStep = 32;
  layout.stamp = 1000;
  std::vector<std::uint8_t> data(32, 0);
  const float p0[3] = {1, 2, 3}, p1[3] = {4, 5, 6};
  const std::uint32_t t1 = 700;
  std::memcpy(data.data(), p0, 12);
  std::memcpy(data.data() + 16, p1, 12);
  std::memcpy(data.data() + 28, &t1, 4);
  const DecodedCloud d = decodePointCloud2(layout, data.data(), data.size());
  ASSERT_EQ(d.cloud.size(), 2u);
  EXPECT_EQ(d.cloud.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(d.cloud.timeOffset, (std::vector<std::uint32_t>{0, 700}));
  EXPECT_EQ(d.timeSource, PointTimeSource::OusterT);
  // Found by fuzzing: width 0 with a height of billions is an empty cloud at once, not a long loop.
  layout.width = 0;
  layout.height = 4'000'000'000u;
  EXPECT_EQ(decodePointCloud2(layout, data.data(), data.size()).cloud.size(), 0u);
  // A row_step smaller than a row, a field beyond point_step, no x: clear reasons.
  layout.width = 2;
  layout.height = 2;
  layout.rowStep = 16;
  EXPECT_THROW(decodePointCloud2(layout, data.data(), data.size()), InputError);
  layout.height = 1;
  layout.fields[3].offset = 14;
  EXPECT_THROW(decodePointCloud2(layout, data.data(), data.size()), InputError);
  layout.fields.erase(layout.fields.begin());
  try {
    decodePointCloud2(layout, data.data(), data.size());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "PointCloud2 without x field");
  }
}

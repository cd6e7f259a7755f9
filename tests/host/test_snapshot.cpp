// Snapshots: colour modes, the temperature colour bar and the section option, on a small map.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "gpu/context.hpp"
#include "gpu/thermal_fusion.hpp"
#include "core/colormap.hpp"
#include "host/snapshot.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::host {
namespace {

// A 2 m x 2 m wall in the plane y = 0, 5 cm spacing: left half 20 C, right half 60 C and hot.
std::vector<MapPoint> wall() {
  std::vector<MapPoint> p;
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 40; ++k) {
      MapPoint m;
      m.position = {-1.0f + 0.05f * float(i), 0.0f, -1.0f + 0.05f * float(k)};
      m.rgb = {10, 200, 30};
      m.observations = 1;
      const bool right = i >= 20;
      m.temperature = right ? 60.0f : 20.0f;
      m.hotProbability = right ? 1.0f : 0.0f;
      p.push_back(m);
    }
  return p;
}

std::uint32_t at(const Snapshot& s, int x, int y) { return s.rgba[std::size_t(y) * s.width + x] & 0xffffffu; }

class SnapshotTest : public test::GpuTest {};

TEST_F(SnapshotTest, ModesColourTheWallAsExpected) {
  SnapshotOptions o;
  o.view = "front";  // orthographic, looking along +y: x to the right, z up
  o.width = 320;
  o.height = 200;
  o.edl = 0;
  o.mode = RenderMode::Rgb;
  const Snapshot rgb = renderSnapshot(context(), wall(), o, 0.05);
  EXPECT_EQ(at(rgb, 160, 100), 0x1ec80au) << "RGB (10, 200, 30) packed R low";
  o.mode = RenderMode::Semantic;
  const Snapshot sem = renderSnapshot(context(), wall(), o, 0.05);
  EXPECT_EQ(at(sem, 130, 100), 0xa0a0a0u) << "left half: grey geometry";
  EXPECT_EQ(at(sem, 190, 100), 0x1e1ee6u) << "right half: hot, red";
  // With the semantic layer's labels: its anomalies, hot red and cold blue, whatever the hot
  // probability says.
  o.semantic.assign(wall().size(), 0);
  for (std::size_t i = 0; i < o.semantic.size(); ++i) o.semantic[i] = wall()[i].position.x < 0 ? -1 : 0;
  const Snapshot labelled = renderSnapshot(context(), wall(), o, 0.05);
  EXPECT_EQ(at(labelled, 130, 100), 0xeb5a28u) << "left half: a cold anomaly, blue";
  EXPECT_EQ(at(labelled, 190, 100), 0xa0a0a0u) << "right half: in no anomaly, grey";
  o.semantic.pop_back();
  EXPECT_THROW(renderSnapshot(context(), wall(), o, 0.05), InputError);
  o.semantic.clear();
  o.mode = RenderMode::Temperature;
  o.range = std::make_pair(0.0f, 100.0f);
  const Snapshot t = renderSnapshot(context(), wall(), o, 0.05);
  EXPECT_EQ(t.rangeLo, 0.0f);
  EXPECT_NE(at(t, 130, 100), at(t, 190, 100)) << "20 C and 60 C get different colours";
  // The colour bar: near the right edge, hottest colour at its top, coldest at its bottom.
  const int barX = 320 - 70 - 12 + 6, top = (200 - 120) / 2 + 1, bottom = top + 117;
  const std::uint32_t hot = at(t, barX, top);
  EXPECT_GE(hot & 0xff, 248u) << "pale yellow, about (252, 255, 164)";
  EXPECT_GE((hot >> 8) & 0xff, 245u);
  EXPECT_NEAR(double(hot >> 16), 162.0, 8.0);
  EXPECT_LT(at(t, barX, bottom) & 0xff, 10u) << "near black";
}

SnapshotOptions frontView(RenderMode mode) {
  SnapshotOptions o;
  o.view = "front";  // orthographic, looking along +y: x to the right, z up, about 70 px per metre
  o.width = 320;
  o.height = 200;
  o.edl = 0;
  o.mode = mode;
  return o;
}

// Voxels seen only by the thermal camera have observations but no RGB sample (and a black mean
// colour): grey in rgb mode, not black. A sampled black stays black; points that do not know
// (an old PLY) are guessed from their colour, as before.
TEST_F(SnapshotTest, RgbModeGreysVoxelsWithoutAnRgbSample) {
  std::vector<MapPoint> p = wall();
  for (MapPoint& m : p) {
    m.rgbSampled = m.position.x < 0;
    if (m.position.x >= 0) m.rgb = {0, 0, 0};  // thermal only
  }
  const Snapshot s = renderSnapshot(context(), p, frontView(RenderMode::Rgb), 0.05);
  EXPECT_EQ(at(s, 130, 100), 0x1ec80au) << "coloured";
  EXPECT_EQ(at(s, 190, 100), kUncolouredGrey & 0xffffffu) << "thermal only: neutral grey";
  for (MapPoint& m : p) m.rgb = {0, 0, 0};
  const Snapshot black = renderSnapshot(context(), p, frontView(RenderMode::Rgb), 0.05);
  EXPECT_EQ(at(black, 130, 100), 0x000000u) << "an RGB sample of black is black";
  EXPECT_EQ(at(black, 190, 100), kUncolouredGrey & 0xffffffu);
  for (MapPoint& m : p) m.rgbSampled.reset();
  const Snapshot unknown = renderSnapshot(context(), p, frontView(RenderMode::Rgb), 0.05);
  EXPECT_EQ(at(unknown, 190, 100), kUncolouredGrey & 0xffffffu) << "observed but black, not known: uncoloured";
}

// The fusion's blend, I_fused = w I_thermal + (1 - w) I_visible, w = w_hot 0.7 where the hot
// probability >= 0.5 and w_base 0.3 elsewhere; I_thermal = the fusion's colour map (ironbow) at
// the level round(255 (T - lo) / (hi - lo)). Bands of the wall, left to right (0.5 m each):
// 20 C not hot, 60 C hot, no temperature, 60 C hot without an RGB sample.
TEST_F(SnapshotTest, FusedModeIsTheFusionsWeightedBlend) {
  std::vector<MapPoint> p = wall();
  const glm::u8vec3 rgb{10, 200, 30};
  for (MapPoint& m : p) {
    const int band = int(std::floor((m.position.x + 1.0f) / 0.5f));
    m.rgbSampled = band != 3;
    m.rgb = band == 3 ? glm::u8vec3(0, 0, 0) : rgb;
    m.temperature = band == 0 ? 20.0f : band == 2 ? std::nanf("") : 60.0f;
    m.hotProbability = band == 0 || band == 2 ? 0.0f : band == 1 ? 0.5f : 1.0f;
  }
  SnapshotOptions o = frontView(RenderMode::Fused);
  o.range = std::make_pair(0.0f, 100.0f);
  EXPECT_EQ(o.wHot, gpu::FusionConfig{}.wHot);
  EXPECT_EQ(o.wBase, gpu::FusionConfig{}.wBase);
  const Snapshot s = renderSnapshot(context(), p, o, 0.05);
  const auto lut = colormapLut(Colormap::Ironbow);
  const auto blend = [&](std::uint32_t thermal, glm::u8vec3 visible, double w) {
    std::uint32_t out = 0;
    for (int k = 0; k < 3; ++k) {
      const double v = w * double((thermal >> (8 * k)) & 255u) + (1 - w) * double(visible[k]);
      out |= std::uint32_t(std::lround(v)) << (8 * k);
    }
    return out;
  };
  const std::uint32_t at20 = lut[51], at60 = lut[153];  // 0.2 and 0.6 of 255
  const glm::u8vec3 grey{110, 110, 110};
  EXPECT_EQ(at(s, 108, 100), blend(at20, rgb, 0.3)) << "not hot: w_base";
  EXPECT_EQ(at(s, 143, 100), blend(at60, rgb, 0.7)) << "hot probability 0.5 is hot: w_hot";
  EXPECT_EQ(at(s, 177, 100), 0x1ec80au) << "no temperature: the mean colour";
  EXPECT_EQ(at(s, 212, 100), blend(at60, grey, 0.7)) << "no RGB sample: blended with the neutral grey";
  o.wHot = 1.0f;
  EXPECT_EQ(at(renderSnapshot(context(), p, o, 0.05), 143, 100), at60 & 0xffffffu) << "w_hot 1: the colour map alone";
}

// A 6 m x 4 m x 3 m box (red, every 5 cm of its sides) on a 400 m x 400 m plane of far sparse
// returns (green, one every 4 m): the structure is the box, whatever the plane's extent.
std::vector<MapPoint> boxOnAFarPlane() {
  std::vector<MapPoint> p;
  const auto add = [&](float x, float y, float z, glm::u8vec3 rgb) {
    MapPoint m;
    m.position = {x, y, z};
    m.rgb = rgb;
    m.observations = 1;
    m.temperature = 20;
    p.push_back(m);
  };
  const glm::u8vec3 red{230, 20, 20}, green{20, 230, 20};
  for (float a = 0; a <= 6.0f; a += 0.05f)
    for (float z = 0; z <= 3.0f; z += 0.05f) add(a, 0, z, red), add(a, 4, z, red);
  for (float b = 0; b <= 4.0f; b += 0.05f)
    for (float z = 0; z <= 3.0f; z += 0.05f) add(0, b, z, red), add(6, b, z, red);
  for (float a = 0; a <= 6.0f; a += 0.05f)
    for (float b = 0; b <= 4.0f; b += 0.05f) add(a, b, 3, red);
  for (float x = -200; x <= 200; x += 4)
    for (float y = -200; y <= 200; y += 4) add(x, y, -0.1f, green);
  return p;
}

// The share of the image's width and height that the pixels of a colour span.
std::pair<double, double> spanOf(const Snapshot& s, std::uint32_t colour) {
  int x0 = s.width, x1 = -1, y0 = s.height, y1 = -1;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      if (at(s, x, y) == colour) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  if (x1 < 0) return {0, 0};
  return {double(x1 - x0 + 1) / s.width, double(y1 - y0 + 1) / s.height};
}

TEST_F(SnapshotTest, TheStructureFillsTheFrameWhateverTheFarSparseReturns) {
  const std::vector<MapPoint> map = boxOnAFarPlane();
  const StructureBox structure = structureBox(map);
  EXPECT_NEAR(structure.lo.x(), 0.0, 0.1);
  EXPECT_NEAR(structure.hi.x(), 6.0, 0.1);
  EXPECT_NEAR(structure.hi.y(), 4.0, 0.1);
  EXPECT_NEAR(structure.hi.z(), 3.0, 0.1);
  SnapshotOptions o;
  o.width = 480;
  o.height = 320;
  o.edl = 0;
  o.frameStructure = true;
  const Snapshot framed = renderSnapshot(context(), map, o, 0.05);
  const auto [w, h] = spanOf(framed, 0x1414e6u);
  EXPECT_GT(std::max(w, h), 0.85) << "the box spans " << w << " x " << h << " of the frame";
  EXPECT_GT(std::min(w, h), 0.5);
  // Far returns outside the structure (grown by a fifth) are drawn faded, not in their colour:
  // the plane's own colour only near the box, though its points cover the whole frame.
  EXPECT_LT(spanOf(framed, 0x14e614u).first, 0.6);
  // Framed on every point (the bounding box of everything) the box is a speck.
  o.frameStructure = false;
  const auto [wAll, hAll] = spanOf(renderSnapshot(context(), map, o, 0.05), 0x1414e6u);
  EXPECT_LT(std::max(wAll, hAll), 0.2);
}

TEST_F(SnapshotTest, MarkersOutlineTheirBoxWithTheirNumber) {
  SnapshotOptions o;
  o.view = "front";
  o.width = 320;
  o.height = 200;
  o.edl = 0;
  o.mode = RenderMode::Semantic;
  o.markers = {{7, Eigen::Vector3d(0.2, -0.05, -0.5), Eigen::Vector3d(0.8, 0.05, 0.5), true},
               {8, Eigen::Vector3d(-0.8, -0.05, -0.5), Eigen::Vector3d(-0.2, 0.05, 0.5), false}};
  const Snapshot s = renderSnapshot(context(), wall(), o, 0.05);
  ASSERT_EQ(s.markers.size(), 2u);
  EXPECT_EQ(s.markers[0].id, 7);
  EXPECT_GT(s.markers[0].x0, s.markers[1].x1) << "the hot box lies right of the cold one";
  // The outline's pixels: the hot marker's red on its left edge, the cold one's blue.
  const auto edgeColour = [&](const Snapshot::Drawn& d, std::uint32_t colour) {
    int n = 0;
    for (int y = d.y0 + 10; y <= d.y1 - 10; ++y)
      for (int x = d.x0; x <= d.x0 + 4; ++x) n += at(s, x, y) == colour;
    return n;
  };
  EXPECT_GT(edgeColour(s.markers[0], 0x3c3cffu), 20);
  EXPECT_GT(edgeColour(s.markers[1], 0xff9646u), 20);
  // A marker behind the camera is not drawn.
  o.markers = {{9, Eigen::Vector3d(0, -60, 0), Eigen::Vector3d(1, -59, 1), true}};
  o.view = "iso";
  EXPECT_TRUE(renderSnapshot(context(), wall(), o, 0.05).markers.empty());
}

TEST_F(SnapshotTest, SectionsAndBadOptions) {
  SnapshotOptions o;
  o.view = "front";
  o.width = 320;
  o.height = 200;
  o.edl = 0;
  o.sections.push_back({1, 0, 0, 0});  // keep x >= 0: the left half disappears
  const Snapshot s = renderSnapshot(context(), wall(), o, 0.05);
  EXPECT_EQ(at(s, 190, 100), 0x1ec80au);
  EXPECT_EQ(at(s, 100, 100), 0x202020u) << "background where the section removed the wall";
  EXPECT_THROW(parseRenderMode("x"), UsageError);
  EXPECT_THROW(parseVector4("1,2,3", "--section"), UsageError);
  EXPECT_THROW(parseSize("10x10", "--size"), UsageError);
  EXPECT_EQ(parseSize("1920x1080", "--size"), std::make_pair(1920, 1080));
  o.view = "sideways";
  EXPECT_THROW(renderSnapshot(context(), wall(), o, 0.05), UsageError);
  EXPECT_THROW(renderSnapshot(context(), {}, SnapshotOptions{}, 0.05), InputError);
}

}  // namespace
}  // namespace thermomap::host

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

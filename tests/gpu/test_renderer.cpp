// The splatting renderer against its CPU reference and on a cube of known colours.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/renderer.hpp"
#include "reference/splat.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

constexpr std::uint32_t kRed = 0xff0000ffu, kGreen = 0xff00ff00u, kBlue = 0xffff0000u, kWhite = 0xffffffffu;

// The surface of the cube [-1, 1]^3: face z = -1 red, z = +1 green, x = +-1 blue, y = +-1 white.
std::vector<glm::vec4> cube(int n = 80) {
  std::vector<glm::vec4> p;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const float a = -1.0f + 2.0f * float(i) / float(n), b = -1.0f + 2.0f * float(j) / float(n);
      p.push_back({a, b, -1, packColour(kRed)});
      p.push_back({a, b, 1, packColour(kGreen)});
      p.push_back({-1, a, b, packColour(kBlue)});
      p.push_back({1, a, b, packColour(kBlue)});
      p.push_back({a, -1, b, packColour(kWhite)});
      p.push_back({a, 1, b, packColour(kWhite)});
    }
  return p;
}

// Looking along +z from z = -5: the red face fills a square around the image centre.
RenderView frontView(bool ortho) {
  RenderView v = RenderView::lookAt({0, 0, -5}, {0, 0, 0}, {0, -1, 0}, 200, 160, 40.0, ortho, 4.0);
  v.splatSize = 0.05;
  v.background = 0xff000000u;
  return v;
}

class RendererTest : public test::GpuTest {};

TEST_F(RendererTest, CubeSilhouetteAndColoursAtKnownPixels) {
  for (bool ortho : {false, true}) {
    const RenderView v = frontView(ortho);
    SplatRenderer r(context(), v.width, v.height);
    const auto img = r.render(cube(), v);
    const auto at = [&](int x, int y) { return img[std::size_t(y) * v.width + x]; };
    EXPECT_EQ(at(100, 80), kRed) << "front face at the centre";
    EXPECT_EQ(at(5, 5), 0xff000000u) << "background in the corner";
    // Silhouette: the front face spans +-1 m at 4 m (perspective: 4 m to its plane) or exactly
    // +-1 m (orthographic, 40 px per metre).
    const double half = ortho ? 40.0 : v.focal / 4.0;
    EXPECT_EQ(at(int(99.5 + 0.8 * half), 80), kRed);
    EXPECT_EQ(at(int(99.5 + 1.2 * half), 80), 0xff000000u) << "outside the silhouette";
    EXPECT_EQ(at(80, int(79.5 - 1.2 * half)), 0xff000000u);
    std::size_t red = 0;
    for (auto c : img) red += c == kRed;
    const double expected = (2 * half) * (2 * half);
    EXPECT_NEAR(double(red), expected, 0.1 * expected) << (ortho ? "orthographic" : "perspective");
  }
}

TEST_F(RendererTest, SectionPlaneRevealsTheInside) {
  RenderView v = frontView(false);
  v.sections.push_back({0, 0, 1, 0});  // keep z >= 0: the red face (z = -1) is cut away
  SplatRenderer r(context(), v.width, v.height);
  const auto img = r.render(cube(), v);
  EXPECT_EQ(img[80 * 200 + 100], kGreen) << "the far face, seen from inside";
}

void matchesReference(Context& ctx, SplatRenderer::AtomicPath path) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-3, 3);
  std::vector<glm::vec4> p(30000);
  for (auto& q : p) q = {u(rng), u(rng), u(rng), packColour(static_cast<std::uint32_t>(rng()))};
  RenderView v = RenderView::lookAt({1, -2, -9}, {0, 0, 0}, {0, -1, 0}, 160, 120, 50.0);
  v.sections.push_back({0.2, 0.1, 1, 1.5});
  v.splatSize = 0.1;
  SplatRenderer r(ctx, v.width, v.height, path);
  EXPECT_EQ(r.path(), path);
  const auto gpu = r.render(p, v), cpu = reference::renderSplats(p, v);
  ASSERT_EQ(gpu.size(), cpu.size());
  std::size_t diff = 0, filled = 0;
  for (std::size_t i = 0; i < gpu.size(); ++i) {
    diff += gpu[i] != cpu[i];
    filled += cpu[i] != v.background;
  }
  EXPECT_EQ(diff, 0u);
  EXPECT_GT(filled, gpu.size() / 3);
}

TEST_F(RendererTest, Int64PathMatchesTheCpuReferenceExactly) { matchesReference(context(), SplatRenderer::AtomicPath::Int64); }
TEST_F(RendererTest, TwoPass32PathMatchesTheCpuReferenceExactly) {
  matchesReference(context(), SplatRenderer::AtomicPath::TwoPass32);
}

// Eye-dome lighting on: the GPU's log and exp against the C library's, so within 1 per channel;
// and the lighting must actually shade a good share of the covered pixels.
void matchesReferenceWithEyeDomeLighting(Context& ctx, SplatRenderer::AtomicPath path) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3, 3);
  std::vector<glm::vec4> p(30000);
  for (auto& q : p) q = {u(rng), u(rng), u(rng), packColour(static_cast<std::uint32_t>(rng()) | 0x808080u)};
  RenderView v = RenderView::lookAt({1, -2, -9}, {0, 0, 0}, {0, -1, 0}, 160, 120, 50.0);
  v.splatSize = 0.1;
  v.edl = 0.3f;
  SplatRenderer r(ctx, v.width, v.height, path);
  const auto gpu = r.render(p, v), cpu = reference::renderSplats(p, v);
  RenderView unlit = v;
  unlit.edl = 0;
  const auto flat = reference::renderSplats(p, unlit);
  ASSERT_EQ(gpu.size(), cpu.size());
  int worst = 0;
  std::size_t shaded = 0, covered = 0;
  for (std::size_t i = 0; i < gpu.size(); ++i) {
    for (int k = 0; k < 4; ++k)
      worst = std::max(worst, std::abs(int((gpu[i] >> (8 * k)) & 255u) - int((cpu[i] >> (8 * k)) & 255u)));
    covered += flat[i] != v.background;
    shaded += cpu[i] != flat[i];
  }
  EXPECT_LE(worst, 1) << "largest channel difference";
  EXPECT_GT(covered, gpu.size() / 3);
  EXPECT_GT(shaded, covered / 4) << "eye-dome lighting shaded too few pixels to test it";
}

TEST_F(RendererTest, EyeDomeLightingMatchesTheCpuReferenceWithin1OnInt64Path) {
  matchesReferenceWithEyeDomeLighting(context(), SplatRenderer::AtomicPath::Int64);
}
TEST_F(RendererTest, EyeDomeLightingMatchesTheCpuReferenceWithin1OnTwoPass32Path) {
  matchesReferenceWithEyeDomeLighting(context(), SplatRenderer::AtomicPath::TwoPass32);
}

// Two fronto-parallel planes seen orthographically: white x < 0 at z = 0, green x >= 0 half a
// metre behind. Eye-dome lighting darkens only the far side of the depth step (a pixel is shaded
// by its neighbours that are nearer); flat areas, whose neighbours share their depth, keep their
// colour exactly.
TEST_F(RendererTest, EyeDomeLightingDarkensTheFarSideOfADepthStepOnly) {
  std::vector<glm::vec4> p;
  for (int i = -80; i < 80; ++i)
    for (int j = -80; j <= 80; ++j) {
      const float x = 0.0125f * float(i), y = 0.0125f * float(j);
      p.push_back(x < 0 ? glm::vec4(x, y, 0.0f, packColour(kWhite)) : glm::vec4(x, y, 0.5f, packColour(kGreen)));
    }
  RenderView v = frontView(true);  // 40 px per metre: the step is a column near x = 99.5
  v.edl = 0.3f;
  SplatRenderer r(context(), v.width, v.height);
  const auto img = r.render(p, v);
  std::size_t darkGreen = 0, offStep = 0, whiteChanged = 0, greenFlat = 0;
  int darkest = 255;
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) {
      const std::uint32_t c = img[std::size_t(y) * v.width + x];
      if (c == v.background) continue;
      const int red = int(c & 255u), green = int((c >> 8) & 255u);
      if (red > 0) {
        whiteChanged += c != kWhite;  // the near side: never shaded
        continue;
      }
      if (c == kGreen) {
        ++greenFlat;
        continue;
      }
      ++darkGreen;
      darkest = std::min(darkest, green);
      offStep += std::abs(double(x) - 99.5) > 3.0;
    }
  EXPECT_EQ(whiteChanged, 0u);
  EXPECT_GT(greenFlat, 2000u) << "the far plane's flat area keeps its colour";
  // One column of step pixels along the plane's 2 m height (80 px), shaded by
  // exp(-0.3 * 100 * (ln 5.5 - ln 5)) = 0.057 where one neighbour is nearer.
  EXPECT_GE(darkGreen, 78u);
  EXPECT_LE(darkGreen, 3u * 82u);
  EXPECT_EQ(offStep, 0u) << "shaded pixels away from the step";
  EXPECT_LE(darkest, 20) << "255 x 0.057 = 15";
}

TEST_F(RendererTest, BadViewsAreClearErrors) {
  SplatRenderer r(context(), 32, 32);
  RenderView v = frontView(false);
  EXPECT_THROW(r.render(cube(4), v), GpuError);  // size mismatch
  v.width = v.height = 32;
  v.sections.assign(5, Eigen::Vector4d(0, 0, 1, 0));
  EXPECT_THROW(r.render(cube(4), v), GpuError);
  v.sections = {Eigen::Vector4d(0, 0, 0, 1)};
  EXPECT_THROW(r.render(cube(4), v), GpuError);
  v.sections.clear();
  EXPECT_EQ(r.render({}, v)[0], 0xff000000u);  // no points: background
  EXPECT_THROW(SplatRenderer(context(), 0, 10), GpuError);
}

}  // namespace
}  // namespace thermomap::gpu

#include "gpu/renderer.hpp"

#include <bit>
#include <cmath>

#include "gpu/context.hpp"
#include "gpu/error.hpp"
#include "gpu/kernel.hpp"
#include "gpu/renderer_types.hpp"
#include "gpu/stream.hpp"

namespace thermomap::gpu {

RenderView RenderView::lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up,
                              int width, int height, double fovYDegrees, bool orthographic, double orthoHeight) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) x = z.cross(std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // down in the image
  Eigen::Matrix3d R_W_V;
  R_W_V.col(0) = x;
  R_W_V.col(1) = y;
  R_W_V.col(2) = z;
  Eigen::Isometry3d T_W_V = Eigen::Isometry3d::Identity();
  T_W_V.linear() = R_W_V;
  T_W_V.translation() = eye;
  RenderView v;
  v.T_V_W = T_W_V.inverse();
  v.width = width;
  v.height = height;
  v.orthographic = orthographic;
  v.focal = orthographic ? height / orthoHeight : 0.5 * height / std::tan(0.5 * fovYDegrees * M_PI / 180.0);
  return v;
}

float packColour(std::uint32_t rgba) { return std::bit_cast<float>(rgba); }

SplatParams toSplatParams(const RenderView& v, std::size_t count) {
  if (v.width <= 0 || v.height <= 0 || v.width > 16384 || v.height > 16384)
    throw GpuError("SplatRenderer: image size " + std::to_string(v.width) + "x" + std::to_string(v.height) +
                   " must be within 1..16384");
  if (v.sections.size() > 4) throw GpuError("SplatRenderer: at most 4 section planes");
  if (!(v.focal > 0) || !(v.splatSize >= 0) || v.maxSplatRadius < 0 || v.maxSplatRadius > 64)
    throw GpuError("SplatRenderer: focal > 0, splat size >= 0 and max splat radius 0..64 required");
  SplatParams p{};
  const Eigen::Matrix4f m = v.T_V_W.matrix().cast<float>();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) p.T_V_W[c][r] = m(r, c);
  p.proj = {float(v.focal), 0.5f * float(v.width) - 0.5f, 0.5f * float(v.height) - 0.5f, v.orthographic ? 1.0f : 0.0f};
  p.splat = {float(v.splatSize), float(v.maxSplatRadius), 1e-3f, v.edl};
  p.info = {std::uint32_t(v.width), std::uint32_t(v.height), std::uint32_t(count), std::uint32_t(v.sections.size())};
  for (std::size_t k = 0; k < v.sections.size(); ++k) {
    Eigen::Vector4d s = v.sections[k];
    const double n = s.head<3>().norm();
    if (!(n > 0)) throw GpuError("SplatRenderer: a section plane needs a non-zero normal");
    s /= n;
    p.sections[k] = {float(s.x()), float(s.y()), float(s.z()), float(s.w())};
  }
  p.background = {v.background, 0u, 0u, 0u};
  return p;
}

namespace {

KernelDesc splatDesc(const char* shader) { return {shader, {Access::Read, Access::Read, Access::ReadWrite}, 0, 64, {}}; }

}  // namespace

struct SplatRenderer::Impl {
  int width, height;
  AtomicPath path;
  Buffer<SplatParams> params;
  Buffer<std::uint64_t> frame;
  Buffer<std::uint32_t> image;
  std::vector<Kernel> passes;
  Kernel resolve;
  Context* ctx;
};

SplatRenderer::SplatRenderer(Context& context, int width, int height, AtomicPath path) {
  if (width <= 0 || height <= 0) throw GpuError("SplatRenderer: image size must be positive");
  const bool int64 = context.device().features.bufferInt64Atomics;
  if (path == AtomicPath::Auto) path = int64 ? AtomicPath::Int64 : AtomicPath::TwoPass32;
  if (path == AtomicPath::Int64 && !int64) throw GpuError("SplatRenderer: the device has no 64-bit buffer atomics");
  const std::size_t px = std::size_t(width) * std::size_t(height);
  impl_ = std::make_unique<Impl>(Impl{width, height, path, Buffer<SplatParams>(context, 1, "splat params"),
                                      Buffer<std::uint64_t>(context, px, "splat frame"),
                                      Buffer<std::uint32_t>(context, px, "splat image"), {},
                                      Kernel(context, KernelDesc{"splat_resolve",
                                                                 {Access::Read, Access::Read, Access::Read, Access::Write},
                                                                 0, 256, {}}),
                                      &context});
  if (path == AtomicPath::Int64) {
    impl_->passes.emplace_back(context, splatDesc("splat_int64"));
  } else {
    impl_->passes.emplace_back(context, splatDesc("splat_depth32"));
    impl_->passes.emplace_back(context, splatDesc("splat_colour32"));
  }
}

SplatRenderer::~SplatRenderer() = default;
SplatRenderer::AtomicPath SplatRenderer::path() const { return impl_->path; }
const Buffer<std::uint32_t>& SplatRenderer::imageGpu() const { return impl_->image; }
std::vector<std::uint32_t> SplatRenderer::image() const { return impl_->image.download(); }

void SplatRenderer::record(Stream& stream, const Buffer<glm::vec4>& points, std::size_t count, const RenderView& view) {
  Impl& r = *impl_;
  if (view.width != r.width || view.height != r.height)
    throw GpuError("SplatRenderer: view is " + std::to_string(view.width) + "x" + std::to_string(view.height) +
                   ", renderer " + std::to_string(r.width) + "x" + std::to_string(r.height));
  if (count > points.size()) throw GpuError("SplatRenderer: more points than the buffer holds");
  const SplatParams p = toSplatParams(view, count);
  stream.stage("splat");
  stream.update(r.params, &p, sizeof(p));
  stream.fill(r.frame, 0xffffffffu);
  if (count > 0)
    for (const Kernel& k : r.passes)
      stream.dispatch(k, k.groupsFor(count), {&points, &r.params, &r.frame}, nullptr, 0);
  stream.stage("resolve");
  stream.dispatch(r.resolve, r.resolve.groupsFor(std::size_t(r.width) * r.height),
                  {&points, &r.params, &r.frame, &r.image}, nullptr, 0);
}

std::vector<std::uint32_t> SplatRenderer::render(const std::vector<glm::vec4>& points, const RenderView& view) {
  Buffer<glm::vec4> b(*impl_->ctx, std::max<std::size_t>(points.size(), 1), "render points");
  if (!points.empty()) b.upload(points);
  Stream s(*impl_->ctx);
  s.begin();
  record(s, b, points.size(), view);
  s.run();
  return image();
}

}  // namespace thermomap::gpu

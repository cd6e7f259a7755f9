// Fuses one registered thermal + visible pair on the GPU and prints the threshold and the hot
// regions: the library API behind `thermomap fuse`.
//   example_fuse_pair THERMAL.png VISIBLE.png
#include <cstdio>

#include "gpu/context.hpp"
#include "gpu/stream.hpp"
#include "gpu/thermal_fusion.hpp"
#include "core/colormap.hpp"
#include "host/image_io.hpp"

int main(int argc, char** argv) {
  using namespace thermomap;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s THERMAL.png VISIBLE.png\n", argv[0]);
    return 2;
  }
  try {
    const Image thermal = host::readThermalImage(argv[1]);
    const Image visible = host::readVisibleImage(argv[2]);
    gpu::FusionConfig config;  // identity radiometry, k = 1.5, percentiles 1% / 99%, alpha 0.6
    config.colormap = colormapLut(Colormap::Ironbow);
    gpu::Context context;
    gpu::ThermalFusion fusion(context, visible.width, visible.height, thermal.width, thermal.height, config);
    gpu::Stream stream(context);
    stream.begin();
    fusion.record(stream, visible, thermal);
    stream.run();
    const gpu::FusionThreshold t = fusion.threshold();
    std::printf("mu %.2f sigma %.2f T_min %.2f T_max %.2f T_adaptive %.3f: %u hot regions\n", double(t.mu),
                double(t.sigma), double(t.tMin), double(t.tMax), double(t.tAdaptive), t.regions);
    for (const gpu::HotRegion& r : fusion.regions())
      std::printf("  #%u: %u px, box %d,%d %dx%d, max %.1f, mean %.1f\n", r.id, r.areaPx, r.x, r.y, r.w, r.h,
                  double(r.maxC), double(r.meanC));
    for (const gpu::StageTime& s : stream.stageTimes()) std::printf("  %-20s %7.2f ms GPU\n", s.name.c_str(), s.gpuMs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "example_fuse_pair: %s\n", e.what());
    return 1;
  }
  return 0;
}

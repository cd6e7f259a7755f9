#pragma once
// The materials of an industrial site, with long-wave emissivities and LiDAR return shares of
// the real surfaces (painted and bare metals, insulation cladding, concrete, render, roofing),
// shared by the generated scenes.
#include "drivers/sim/scene.hpp"

namespace thermomap::drivers::sim {

// Material indices into the scene they were added to.
struct SiteMaterials {
  int concrete, pad, asphalt;           // plinths, the yard's slab, the road beyond
  int yellowSteel, greySteel;           // painted structural steel, painted pipes and machines
  int tankPaint, motorPaint;            // white tank coating, blue motor enamel
  int cladding;                         // painted jacket over pipe insulation
  int galvanised, stainless;            // bare metals: emissivity 0.2-0.3, they mirror the sky
  int cable;                            // black PVC cable sheath
  int render, brick, roofing, glass, wood;
};

SiteMaterials addSiteMaterials(Scene& scene);

}  // namespace thermomap::drivers::sim

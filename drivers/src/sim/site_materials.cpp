#include "sim/site_materials.hpp"

namespace thermomap::drivers::sim {

// Emissivities (8-14 um) from the usual tables: concrete 0.92-0.95, paint 0.90-0.95 whatever its
// colour, weathered galvanised steel 0.23-0.28, dull stainless steel about 0.3, glass 0.84-0.92.
// Solar gain and lag: thin metal answers the sun within half an hour, a concrete wall over hours,
// a tank with its contents slower still. LiDAR return share: black and specular surfaces less.
SiteMaterials addSiteMaterials(Scene& s) {
  SiteMaterials m{};
  m.concrete = s.addMaterial({"concrete", Texture::Concrete, {0.55, 0.54, 0.52}, 0.94, 36.0, 2.5, false, 1.0});
  m.pad = s.addMaterial({"concrete slab", Texture::Paving, {0.48, 0.47, 0.45}, 0.93, 40.0, 1.5, false, 1.0});
  m.asphalt = s.addMaterial({"asphalt", Texture::Asphalt, {0.18, 0.18, 0.19}, 0.95, 35.0, 1.5, false, 0.6});
  m.yellowSteel = s.addMaterial({"yellow painted steel", Texture::Metal, {0.62, 0.50, 0.10}, 0.92, 25.0, 0.5, false, 1.0});
  m.greySteel = s.addMaterial({"grey painted steel", Texture::Metal, {0.45, 0.47, 0.50}, 0.93, 25.0, 0.6, false, 1.0});
  m.tankPaint = s.addMaterial({"white tank coating", Texture::Metal, {0.80, 0.80, 0.78}, 0.92, 20.0, 3.0, false, 1.0});
  m.motorPaint = s.addMaterial({"blue motor enamel", Texture::Metal, {0.10, 0.20, 0.45}, 0.93, 25.0, 1.0, false, 1.0});
  m.cladding = s.addMaterial({"painted insulation cladding", Texture::Metal, {0.70, 0.71, 0.72}, 0.90, 30.0, 0.3, false, 1.0});
  m.galvanised = s.addMaterial({"galvanised steel", Texture::Metal, {0.55, 0.56, 0.58}, 0.25, 20.0, 0.4, false, 0.8});
  m.stainless = s.addMaterial({"stainless steel", Texture::Metal, {0.62, 0.62, 0.63}, 0.30, 20.0, 0.5, false, 0.8});
  m.cable = s.addMaterial({"black cable sheath", Texture::Asphalt, {0.05, 0.05, 0.05}, 0.95, 30.0, 0.5, false, 0.4});
  m.render = s.addMaterial({"rendered wall", Texture::Concrete, {0.70, 0.68, 0.62}, 0.93, 30.0, 3.0, false, 1.0});
  m.brick = s.addMaterial({"brick", Texture::Paving, {0.50, 0.28, 0.20}, 0.93, 34.0, 2.5, false, 1.0});
  m.roofing = s.addMaterial({"bitumen roofing", Texture::Asphalt, {0.15, 0.15, 0.16}, 0.92, 40.0, 0.8, false, 0.6});
  m.glass = s.addMaterial({"window glass", Texture::Glass, {0.20, 0.22, 0.25}, 0.84, 14.0, 0.6, true, 1.0});
  m.wood = s.addMaterial({"wood", Texture::Bark, {0.45, 0.30, 0.18}, 0.92, 25.0, 0.8, false, 1.0});
  return m;
}

}  // namespace thermomap::drivers::sim

// Image regions where the VPL singularity shows (§5 of the report, Fig. 9-10): corners, where
// bounding the geometry term removes short-range light, and glossy surfaces, where it changes
// the highlights. One mask per region, for region-wise error tables (`manylight regions`,
// `manylight compare --regions`).
//   corner   the pixel-centre hit point has nearby geometry: at least `corner_fraction` of
//            `corner_rays` cosine-distributed rays of length corner_radius x the scene's
//            bounding radius hit something (a short-range ambient occlusion test);
//   glossy   the visible BSDF is not Lambertian (BSDF::is_lambertian) and not purely specular;
//   covered  the camera ray hits a surface at all.
#pragma once
#include "core/image.h"
#include "scene/scene.h"

namespace ml {

struct RegionOptions {
  float corner_radius = 0.05f;  // relative to the scene's bounding radius
  int corner_rays = 32;
  float corner_fraction = 0.25f;
};

// An image of the scene's film size: R = corner, G = glossy, B = covered (each 0 or 1).
// Throws ml::Error for options out of range.
Image classify_regions(const Scene& scene, const RegionOptions& opt);

}  // namespace ml

// The receiver seen through a pixel's centre (pinhole / lens centre): what tests, benchmarks
// and screen-space tools use when they want one deterministic receiver per pixel.
#pragma once
#include "manylight/receiver.h"
#include "scene/scene.h"

namespace ml {

// The prepared receiver at pixel (x, y), or false when the centre ray misses or hits a
// purely specular surface (nothing for a VPL to light).
inline bool pixel_centre_receiver(const Scene& scene, int x, int y, Receiver& out) {
  Ray ray = scene.camera.generate_ray(Vec2(float(x) + 0.5f, float(y) + 0.5f), Vec2(0.5f, 0.5f));
  SurfaceInteraction si;
  if (!scene.intersect(ray, si) || !si.bsdf->has_non_delta()) return false;
  out = Receiver{si, si.to_local(-ray.d), BSDFContext{si.uv, TransportMode::Radiance}};
  prepare_receiver(out);
  return true;
}

}  // namespace ml

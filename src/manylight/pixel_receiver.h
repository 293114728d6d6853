// The receiver seen through a pixel's centre (pinhole / lens centre): what tests, benchmarks
// and screen-space tools use when they want one deterministic receiver per pixel.
#pragma once
#include "render/receiver.h"
#include "scene/scene.h"

namespace ml {

// The prepared receiver at film position `film` (pixel (x, y) spans [x, x + 1) x [y, y + 1)),
// or false when the ray misses or hits a purely specular surface (nothing for a VPL to light).
inline bool film_receiver(const Scene& scene, Vec2 film, Receiver& out) {
  Ray ray = scene.camera.generate_ray(film, Vec2(0.5f, 0.5f));
  SurfaceInteraction si;
  if (!scene.intersect(ray, si) || !si.bsdf->has_non_delta()) return false;
  out = Receiver{si, si.to_local(-ray.d), BSDFContext{si.uv, TransportMode::Radiance}};
  prepare_receiver(out);
  return true;
}

// The receiver through the centre of pixel (x, y).
inline bool pixel_centre_receiver(const Scene& scene, int x, int y, Receiver& out) {
  return film_receiver(scene, Vec2(float(x) + 0.5f, float(y) + 0.5f), out);
}

}  // namespace ml

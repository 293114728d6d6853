// Scenes, VPL sets and receivers shared by the Lightcuts test files.
#pragma once
#include <string>
#include <vector>

#include "core/error.h"
#include "io/loaders.h"
#include "manylight/evaluate/reconstruction_cuts.h"
#include "manylight/generate/random_walk.h"
#include "manylight/pixel_receiver.h"
#include "scene/bsdfs.h"
#include "scene/lights.h"
#include "scene/texture.h"

namespace lightcuts_test {

using namespace ml;

inline const std::string kBox = std::string(MANYLIGHT_SHARED_DIR) + "/references/cornell-box/scene.xml";

inline Scene cornell(int size) {
  Scene s = load_scene(kBox);
  s.film.width = s.film.height = size;
  s.build();
  return s;
}

// The Cornell box with every kind of light and non-Lambertian surfaces, so that all three
// trees and both material-bound branches are exercised: a Phong left wall, a rough gold tall
// box, a point, a spot and a directional light and a constant environment.
// The Cornell box with a Phong left wall and a rough-metal tall box, and (glossy_floor) a
// rough-plastic floor and a principled short box too, plus delta and environment lights.
inline Scene mixed_scene(int size, bool glossy_floor = false) {
  Scene s = load_scene(kBox);
  s.film.width = s.film.height = size;
  int glossy = int(s.bsdfs.size()), metal = glossy + 1, plastic = glossy + 2, principled = glossy + 3;
  s.bsdfs.push_back(make_phong(constant_texture(RGB(0.4f, 0.1f, 0.1f)), constant_texture(RGB(0.3f)), 30.f));
  s.bsdfs.push_back(make_rough_conductor(MicrofacetType::GGX, 0.3f, 0.3f, RGB(0.2f, 0.4f, 1.4f),
                                         RGB(3.9f, 2.4f, 1.6f), constant_texture(RGB(1.f))));
  s.bsdfs.push_back(make_rough_plastic(MicrofacetType::GGX, 0.1f, 1.5f, 1.f, constant_texture(RGB(0.5f, 0.35f, 0.2f)),
                                       constant_texture(RGB(1.f)), true));
  s.bsdfs.push_back(make_principled(constant_texture(RGB(0.6f, 0.6f, 0.7f)), 0.7f, 0.25f, 0.5f));
  int changed = 0, wanted = glossy_floor ? 4 : 2;
  for (TriangleMesh& m : s.meshes) {
    if (m.name.find("leftwall") != std::string::npos) m.bsdf = glossy, ++changed;
    if (m.name.find("tallbox") != std::string::npos) m.bsdf = metal, ++changed;
    if (glossy_floor && m.name.find("floor") != std::string::npos) m.bsdf = plastic, ++changed;
    if (glossy_floor && m.name.find("shortbox") != std::string::npos) m.bsdf = principled, ++changed;
  }
  if (changed != wanted) fail("mixed_scene: expected {} meshes to change, changed {}", wanted, changed);
  s.lights.push_back(make_point_light(Vec3(0.4f, 1.6f, 0.3f), RGB(0.5f, 0.4f, 0.3f)));
  s.lights.push_back(make_spot_light(Transform::lookat(Vec3(-0.4f, 1.9f, 0.2f), Vec3(-0.3f, 0.f, 0.1f), Vec3(0, 0, 1)),
                                     RGB(2.f), 30.f, 20.f));
  s.lights.push_back(make_directional_light(normalize(Vec3(0.2f, -1.f, -0.3f)), RGB(0.5f)));
  s.lights.push_back(make_constant_light(RGB(0.05f)));
  s.build();
  return s;
}

inline VPLSet make_vpls(const Scene& s, size_t n, uint64_t seed) {
  RandomWalkOptions o;
  o.target_vpls = n;
  o.direct_as_vpls = true;
  o.seed = seed;
  uint64_t rays = 0;
  return generate_random_walk_vpls(s, o, rays);
}

inline std::vector<Receiver> camera_receivers(const Scene& s) {
  std::vector<Receiver> out;
  for (int y = 0; y < s.film.height; ++y)
    for (int x = 0; x < s.film.width; ++x) {
      Receiver r;
      if (pixel_centre_receiver(s, x, y, r)) out.push_back(r);
    }
  return out;
}

// One receiver per pixel: through its centre, or (jitter_seed > 0) through a random point of it,
// as another anti-aliasing sample would be.
inline ReceiverGrid camera_grid(const Scene& s, uint64_t jitter_seed = 0) {
  ReceiverGrid g;
  g.width = s.film.width;
  g.height = s.film.height;
  g.receivers.resize(size_t(g.width) * size_t(g.height));
  g.valid.assign(g.receivers.size(), 0);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const size_t p = size_t(y) * size_t(g.width) + size_t(x);
      Vec2 at(float(x) + 0.5f, float(y) + 0.5f);
      if (jitter_seed > 0) {
        PCG32 rng(jitter_seed, p);
        at = Vec2(float(x) + rng.next_float(), float(y) + rng.next_float());
      }
      g.valid[p] = film_receiver(s, at, g.receivers[p]) ? 1 : 0;
    }
  return g;
}

}  // namespace lightcuts_test

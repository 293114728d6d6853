// What a ray hits: the surface interaction (rays and raw hits are in core/ray.h).
#pragma once
#include <cstdint>

#include "core/ray.h"
#include "core/vec.h"
#include "scene/bsdf.h"

namespace ml {

struct SurfaceInteraction {
  Vec3 p;
  Vec3 ng;         // geometric normal (unit; sign from the winding, only |cos| is used with it)
  Frame shading;   // z = shading normal: BSDFs, emission side and cosines use this
  Vec2 uv;
  float t = 0;
  uint32_t mesh = 0, prim = 0;
  const BSDF* bsdf = nullptr;
  int light = -1;  // area light index when the surface emits

  Vec3 to_local(const Vec3& w) const { return shading.to_local(w); }
  Vec3 to_world(const Vec3& w) const { return shading.to_world(w); }
  Vec3 ns() const { return shading.n; }
  // Whether w is on the same side of the true surface (ng, taken on ns's side) as of the
  // shading normal. Where it is not, a path following w would pass through the surface
  // (shading-normal light leaks into closed objects); transport stops there (as Mitsuba).
  bool same_side_of_both_normals(const Vec3& w) const {
    const float g = dot(w, ng), s = dot(w, shading.n);
    return dot(ng, shading.n) >= 0.f ? g * s > 0.f : g * s < 0.f;
  }
  // A ray leaving the surface along w, started on the side w points to.
  Ray spawn(const Vec3& w) const {
    return Ray{offset_ray_origin(p, dot(w, ng) > 0 ? ng : -ng), w, 0.f, kInfinity};
  }
  // A shadow ray toward `target` that stops short of it (target is on another surface).
  Ray spawn_to(const Vec3& target) const {
    Vec3 d = target - p;
    Vec3 o = offset_ray_origin(p, dot(d, ng) > 0 ? ng : -ng);
    Vec3 od = target - o;
    float dist = length(od);
    return Ray{o, od / dist, 0.f, dist * (1.f - 1e-4f)};
  }
};

}  // namespace ml

// Rays, robust ray origins and the raw result of a closest-hit query: the types the
// acceleration structure (accel/) and everything above it share.
#pragma once
#include <cmath>
#include <cstdint>

#include "core/vec.h"

namespace ml {

struct Ray {
  Vec3 o, d;
  float tmin = 0.f, tmax = kInfinity;
  Vec3 at(float t) const { return o + d * t; }
};

// Robust ray origin (Wächter & Binder, Ray Tracing Gems ch. 6): nudge p along n by a few
// ulps of its own magnitude, so self-intersection is avoided at every scale without an epsilon.
inline Vec3 offset_ray_origin(const Vec3& p, const Vec3& n) {
  constexpr float kOrigin = 1.0f / 32.0f, kFloatScale = 1.0f / 65536.0f, kIntScale = 256.0f;
  Vec3 r;
  for (int i = 0; i < 3; ++i) {
    int of = int(kIntScale * n[i]);
    int bits;
    float pi = p[i];
    __builtin_memcpy(&bits, &pi, 4);
    bits += (pi < 0) ? -of : of;
    float moved;
    __builtin_memcpy(&moved, &bits, 4);
    r[i] = std::abs(pi) < kOrigin ? pi + kFloatScale * n[i] : moved;
  }
  return r;
}

// The raw result of a closest-hit query.
struct Hit {
  float t = kInfinity;
  uint32_t mesh = ~0u, prim = ~0u;
  float b1 = 0, b2 = 0;  // barycentrics of vertices 1 and 2
  bool valid() const { return mesh != ~0u; }
};

// Where a surface's shading normal differs from its geometric one: whether direction d (any
// length, dot_shading = dot(shading normal, d), dot_geometric = dot(geometric normal turned to
// the shading hemisphere, d)) leaves on a side both agree on, with the geometric cosine clear
// of the tangent plane. Light along the surface itself (a pair of points on one face, where
// visibility is undefined and only the bent shading cosine would light them) counts as not.
inline constexpr float kMinGeometricCos = 1e-3f;
inline bool consistent_side(float dot_shading, float dot_geometric, float len2_d) {
  return dot_shading * dot_geometric > 0.f && dot_geometric * dot_geometric > kMinGeometricCos * kMinGeometricCos * len2_d;
}

}  // namespace ml

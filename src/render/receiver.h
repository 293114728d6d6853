// A receiver: a row of the many-light matrix (DESIGN.md) — a shading point seen from the
// camera, with what a kernel needs to evaluate light arriving there.
#pragma once
#include "scene/interaction.h"

namespace ml {

struct Receiver {
  SurfaceInteraction si;
  Vec3 wo;  // local shading frame, toward the camera (or the previous path vertex)
  BSDFContext ctx;
  // VPLs deeper than this (light-path vertex index) would make the path longer than the
  // method's max_depth once the camera path to this receiver is counted.
  uint32_t max_vpl_depth = ~0u;
  // Set by prepare_receiver(): a Lambertian receiver's f is one value for every light on
  // the side of wo, so kernels skip the BSDF call per VPL.
  bool lambertian = false;
  RGB f_lambert;
  // Shadow-ray origins nudged to either side of the surface (see spawn_to).
  Vec3 origin_front, origin_back;
};

// One receiver sample of a pixel: the receiver and the weight its entries enter the pixel
// with (the camera path's throughput over the pixel's sample count). Multidimensional
// Lightcuts shades a pixel's samples together (a pixel group of the receiver pass).
struct GatherSample {
  Receiver r;
  RGB weight;
};

inline void prepare_receiver(Receiver& r) {
  r.lambertian = r.si.bsdf->is_lambertian();
  if (r.lambertian) r.f_lambert = r.si.bsdf->f(r.ctx, r.wo, Vec3(0.f, 0.f, r.wo.z >= 0.f ? 1.f : -1.f));
  r.origin_front = offset_ray_origin(r.si.p, r.si.ng);
  r.origin_back = offset_ray_origin(r.si.p, -r.si.ng);
}

// f_x(wo, wi) (wi in the local shading frame): for Lambertian receivers the value computed
// once, which is what the BSDF would return (no texture lookup per light). The side test is
// TwoSided's; a one-sided Diffuse tests signs instead, which differs only where the product of
// the two cosines underflows (both below ~1e-19), where the contribution, times |cos|, is 0.
inline RGB receiver_f(const Receiver& r, const Vec3& wi) {
  if (r.lambertian) return wi.z * r.wo.z > 0.f ? r.f_lambert : RGB(0.f);
  return r.si.bsdf->f(r.ctx, r.wo, wi);
}

// A shadow ray from the receiver to `target`, as SurfaceInteraction::spawn_to but with the
// offsets computed once per receiver.
inline Ray receiver_shadow_ray(const Receiver& r, const Vec3& target) {
  Vec3 o = dot(target - r.si.p, r.si.ng) > 0.f ? r.origin_front : r.origin_back;
  Vec3 od = target - o;
  float dist = length(od);
  return Ray{o, od / dist, 0.f, dist * (1.f - 1e-4f)};
}

}  // namespace ml

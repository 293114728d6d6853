// Lightcuts' material bounds (§6.2): upper bounds of a BSDF's f(wo, wi) |cos wi| over sets of
// directions wi, on which the many-light evaluators' cluster bounds rest (lightcut_bounds.h,
// light_tree.h). Directions are in the local shading frame, as for BSDF (scene/bsdf.h). A bound
// must never be below the true value; it may be loose (microfacet lobes). Each BSDF class's
// bounds are in material_bounds/, one file per family, reached through BSDF::accept; composite
// BSDFs (twosided) ask their nested BSDF's. Tested against sampled values in
// tests/test_bsdfs_energy.cpp.
#pragma once
#include "core/vec.h"
#include "scene/bsdf.h"

namespace ml {

// Upper bound of f(wo, wi)*cos(wi) over all wi for this wo (Lightcuts' material bound, §6.2).
float max_f_cos(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo);

// Upper bound of f(wo, wi)*cos(wi) over the wi at least `angle` radians away from the mirror
// direction of wo, (-wo.x, -wo.y, wo.z): how much a glossy lobe can send off its peak
// (Lightcuts' bound for glossy VPLs). Default: max_f_cos, which holds for any angle.
float max_f_cos_off_mirror(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo, float angle);

// A split of the off-mirror bound into a Lambertian part and a lobe: for every wi,
//   f(wo, wi) <= max_lambert_part(wo) + g(wo, wi),  with g(wo, wi) |cos wi| bounded by
//   max_lobe_f_cos_off_mirror(wo, angle) for the wi at least `angle` from the mirror.
// A glossy VPL's bound toward a receiver is then A cos_y + B (Lightcuts: the Lambertian part
// keeps the cosine an oriented light has). Default: no Lambertian part, the whole bound.
float max_lambert_part(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo);
float max_lobe_f_cos_off_mirror(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo, float angle);

// Upper bound of the same lobe g(wo, wi) |cos wi| over the wi whose half vector
// normalize(wo + wi) is at least theta_h from the normal. Microfacet lobes are a function of
// that angle (through D): a receiver that bounds it over a node's directions stays tight where
// the angle off the mirror does not (toward grazing wo, a lobe that is 1 degree wide in theta_h
// spans tens of degrees off the mirror). Default: the lobe's peak, true for any theta_h.
float max_lobe_f_cos_half_angle(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo, float theta_h);

// Upper bound of f(wo, wi)*|cos(wi)| over the wi with |cos(wi)| <= cos_max: what a lobe
// sends toward grazing directions (Lightcuts' bound for nodes nearly in the receiver's
// tangent plane, such as lights on the same floor). Default: max_f_cos, true for any cos_max.
float max_f_cos_grazing(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo, float cos_max);

// Upper bound of f(wo, wi) itself over all wi (Lightcuts' clamp bound f_x b when the kernel
// bounds G). Default: infinite, no bound known.
float max_f(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo);

}  // namespace ml

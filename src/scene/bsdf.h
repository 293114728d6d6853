// The BSDF interface. Directions are in the local shading frame (z = shading normal) and
// both point away from the surface: wo toward the viewer (or previous vertex), wi toward
// the light (or next vertex). f() excludes the cosine; sample() returns f*|cos wi|/pdf.
// Conventions follow Mitsuba so that its scenes look the same: reflection-only BSDFs are
// one-sided (black when wo or wi is below the surface); `twosided` mirrors them.
#pragma once
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "core/color.h"
#include "core/vec.h"

namespace ml {

class BSDFVisitor;

enum BSDFLobe : uint32_t {
  kLobeNone = 0,
  kLobeDiffuse = 1u << 0,
  kLobeGlossy = 1u << 1,
  kLobeSpecular = 1u << 2,  // a Dirac delta: f() and pdf() are zero, only sample() reaches it
  kLobeReflection = 1u << 3,
  kLobeTransmission = 1u << 4,
};

// Radiance: the path is traced from the camera. Importance: from a light (VPL generation);
// only refraction treats the two differently (the eta^2 radiance scaling).
enum class TransportMode { Radiance, Importance };

struct BSDFContext {
  Vec2 uv;
  TransportMode mode = TransportMode::Radiance;
};

struct BSDFSample {
  Vec3 wi;
  RGB weight;       // f * |cos(wi)| / pdf; for a delta lobe, the lobe's throughput
  float pdf = 0;    // solid angle; for a delta lobe, the discrete probability of choosing it
  uint32_t lobe = kLobeNone;  // the lobe that was sampled (one kind bit | reflection/transmission)
  float eta = 1;    // relative IOR along the sampled direction (1 unless refracted)
  bool valid() const { return pdf > 0 && lobe != kLobeNone; }
};

class BSDF {
 public:
  virtual ~BSDF() = default;
  virtual RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const = 0;
  virtual float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const = 0;
  // u1 picks a lobe, u2 the direction within it.
  virtual BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const = 0;
  // The union of lobes this BSDF has.
  virtual uint32_t lobes() const = 0;
  // Hemispherical reflectance for a wo near the normal: used as a Russian-roulette survival
  // probability and as a cheap "how bright is this surface" estimate. Need not be exact.
  virtual RGB albedo(const BSDFContext& ctx) const = 0;
  // Upper bound of f(wo, wi)*cos(wi) over all wi for this wo (Lightcuts' material bound, §6.2).
  // Must never be below the true value; may be loose for microfacet lobes.
  virtual float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const = 0;
  // Upper bound of f(wo, wi)*cos(wi) over the wi at least `angle` radians away from the
  // mirror direction of wo, (-wo.x, -wo.y, wo.z): how much a glossy lobe can send off its
  // peak (Lightcuts' bound for glossy VPLs). Default: max_f_cos, which holds for any angle.
  virtual float max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    (void)angle;
    return max_f_cos(ctx, wo);
  }
  // A split of the off-mirror bound into a Lambertian part and a lobe: for every wi,
  //   f(wo, wi) <= max_lambert_part(wo) + g(wo, wi),  with g(wo, wi) |cos wi| bounded by
  //   max_lobe_f_cos_off_mirror(wo, angle) for the wi at least `angle` from the mirror.
  // A glossy VPL's bound toward a receiver is then A cos_y + B (Lightcuts: the Lambertian part
  // keeps the cosine an oriented light has). Default: no Lambertian part, the whole bound.
  virtual float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const {
    (void)ctx, (void)wo;
    return 0.f;
  }
  virtual float max_lobe_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    return max_f_cos_off_mirror(ctx, wo, angle);
  }
  // Upper bound of the same lobe g(wo, wi) |cos wi| over the wi whose half vector
  // normalize(wo + wi) is at least theta_h from the normal. Microfacet lobes are a function of
  // that angle (through D): a receiver that bounds it over a node's directions stays tight where
  // the angle off the mirror does not (toward grazing wo, a lobe that is 1 degree wide in theta_h
  // spans tens of degrees off the mirror). Default: the lobe's peak, true for any theta_h.
  virtual float max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const {
    (void)theta_h;
    return max_lobe_f_cos_off_mirror(ctx, wo, 0.f);
  }
  // Upper bound of f(wo, wi)*|cos(wi)| over the wi with |cos(wi)| <= cos_max: what a lobe
  // sends toward grazing directions (Lightcuts' bound for nodes nearly in the receiver's
  // tangent plane, such as lights on the same floor). Default: max_f_cos, true for any cos_max.
  virtual float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    (void)cos_max;
    return max_f_cos(ctx, wo);
  }
  // Upper bound of f(wo, wi) itself over all wi (Lightcuts' clamp bound f_x b when the kernel
  // bounds G). Default: infinite, no bound known.
  virtual float max_f(const BSDFContext& ctx, const Vec3& wo) const {
    (void)ctx, (void)wo;
    return INFINITY;
  }
  virtual std::string to_string() const = 0;
  // A copy whose textures are constants, their values at ctx.uv: f, pdf and sample at that uv
  // return bitwise what this BSDF returns, with no texture lookup (a glossy VPL's BSDF is
  // evaluated at its one uv once per receiver). Valid at ctx.uv only. Null when this BSDF
  // looks up no texture, or keeps nothing a lookup would save.
  virtual std::shared_ptr<const BSDF> with_textures_at(const BSDFContext& ctx) const {
    (void)ctx;
    return nullptr;
  }
  // True when f(wo, wi) does not depend on the directions, only on whether they are on
  // allowed sides (Lambertian, one- or two-sided). Many-light kernels then evaluate f once
  // per receiver or VPL instead of once per pair (the hot loop of Eq. 8).
  virtual bool is_lambertian() const { return false; }
  // Calls the visitor's overload for this BSDF's concrete class (scene/bsdf_visitor.h).
  virtual void accept(BSDFVisitor& visitor) const = 0;

  bool has_delta() const { return lobes() & kLobeSpecular; }
  bool has_non_delta() const { return lobes() & (kLobeDiffuse | kLobeGlossy); }
  // Purely specular (mirror, glass): next-event estimation is pointless there.
  bool is_delta() const { return !has_non_delta(); }
};

using BSDFRef = std::shared_ptr<const BSDF>;

}  // namespace ml

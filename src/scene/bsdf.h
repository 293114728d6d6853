// The BSDF interface. Directions are in the local shading frame (z = shading normal) and
// both point away from the surface: wo toward the viewer (or previous vertex), wi toward
// the light (or next vertex). f() excludes the cosine; sample() returns f*|cos wi|/pdf.
// Conventions follow Mitsuba so that its scenes look the same: reflection-only BSDFs are
// one-sided (black when wo or wi is below the surface); `twosided` mirrors them.
#pragma once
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

// Mitsuba's `dielectric`: a smooth interface between two dielectrics, relative IOR
// eta = int_ior / ext_ior, seen from both sides (wo.z < 0: the ray is inside). Two Dirac lobes:
// mirror reflection with probability F and weight specular_reflectance, and refraction by
// Snell's law with probability 1 - F and weight specular_transmittance, times
// (eta_i / eta_t)^2 in TransportMode::Radiance: radiance is compressed into the smaller solid
// angle on the denser side, importance is not (Veach 1997 Sec. 5.2; pbrt-v4, Mitsuba).
// BSDFSample::eta is the relative IOR eta_t / eta_i across the refraction (Mitsuba's eta_it;
// 1 for reflection). f() and pdf() are zero. Parameters: int_ior, ext_ior,
// specular_reflectance, specular_transmittance.
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

namespace {

class Dielectric final : public BSDF {
 public:
  Dielectric(float eta, TextureRef refl, TextureRef trans)
      : eta_(eta), refl_(std::move(refl)), trans_(std::move(trans)) {}

  RGB f(const BSDFContext&, const Vec3&, const Vec3&) const override { return RGB(0.f); }
  float pdf(const BSDFContext&, const Vec3&, const Vec3&) const override { return 0.f; }

  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2) const override {
    BSDFSample s;
    float cos_t;
    const float r = fresnel_dielectric(wo.z, eta_, &cos_t);
    if (u1 < r) {
      s.wi = reflect_local(wo);
      s.pdf = r;
      s.weight = refl_->eval(ctx.uv);
      s.lobe = kLobeSpecular | kLobeReflection;
      return s;
    }
    const float eta_it = wo.z >= 0.f ? eta_ : 1.f / eta_, eta_ti = 1.f / eta_it;
    s.wi = refract(wo, cos_t, eta_ti);
    s.pdf = 1.f - r;
    s.weight = trans_->eval(ctx.uv);
    if (ctx.mode == TransportMode::Radiance) s.weight *= eta_ti * eta_ti;
    s.lobe = kLobeSpecular | kLobeTransmission;
    s.eta = eta_it;
    return s;
  }

  uint32_t lobes() const override { return kLobeSpecular | kLobeReflection | kLobeTransmission; }
  // Reflected plus transmitted fraction at normal incidence from outside, without the eta^2
  // radiance scaling (a survival probability should not depend on the side).
  RGB albedo(const BSDFContext& ctx) const override {
    float r = fresnel_dielectric(1.f, eta_);
    return refl_->eval(ctx.uv) * r + trans_->eval(ctx.uv) * (1.f - r);
  }
  // Exact for f(), which is zero: both lobes are Dirac deltas.
  float max_f_cos(const BSDFContext&, const Vec3&) const override { return 0.f; }
  float max_f(const BSDFContext&, const Vec3&) const override { return 0.f; }  // f is zero: only delta lobes
  std::string to_string() const override {
    return fmt::format("Dielectric[eta={}, specular_reflectance={}, specular_transmittance={}]", eta_,
                       refl_->to_string(), trans_->to_string());
  }

 private:
  float eta_;
  TextureRef refl_, trans_;
};

}  // namespace

BSDFRef make_dielectric(float int_ior, float ext_ior, TextureRef specular_reflectance,
                        TextureRef specular_transmittance) {
  if (!specular_reflectance || !specular_transmittance)
    fail("dielectric: the '{}' texture is missing",
         !specular_reflectance ? "specular_reflectance" : "specular_transmittance");
  if (!(int_ior > 0.f) || !(ext_ior > 0.f) || !std::isfinite(int_ior) || !std::isfinite(ext_ior))
    fail("dielectric: int_ior and ext_ior must be positive, got {} and {}", int_ior, ext_ior);
  return std::make_shared<Dielectric>(int_ior / ext_ior, std::move(specular_reflectance),
                                      std::move(specular_transmittance));
}

}  // namespace ml

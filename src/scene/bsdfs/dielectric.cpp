// Mitsuba's `dielectric`; see dielectric.h.
#include "scene/bsdfs/dielectric.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

BSDFSample Dielectric::sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2) const {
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

RGB Dielectric::albedo(const BSDFContext& ctx) const {
  float r = fresnel_dielectric(1.f, eta_);
  return refl_->eval(ctx.uv) * r + trans_->eval(ctx.uv) * (1.f - r);
}

std::string Dielectric::to_string() const {
  return fmt::format("Dielectric[eta={}, specular_reflectance={}, specular_transmittance={}]", eta_,
                     refl_->to_string(), trans_->to_string());
}

void Dielectric::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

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

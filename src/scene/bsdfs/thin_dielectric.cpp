// Mitsuba's `thindielectric`; see thin_dielectric.h.
#include "scene/bsdfs/thin_dielectric.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

BSDFSample ThinDielectric::sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2) const {
  BSDFSample s;
  const float r = reflectance(wo.z);
  if (u1 < r) {
    s.wi = reflect_local(wo);
    s.pdf = r;
    s.weight = refl_->eval(ctx.uv);
    s.lobe = kLobeSpecular | kLobeReflection;
  } else {
    s.wi = -wo;
    s.pdf = 1.f - r;
    s.weight = trans_->eval(ctx.uv);
    s.lobe = kLobeSpecular | kLobeTransmission;
  }
  return s;
}

RGB ThinDielectric::albedo(const BSDFContext& ctx) const {
  float r = reflectance(1.f);
  return refl_->eval(ctx.uv) * r + trans_->eval(ctx.uv) * (1.f - r);
}

std::string ThinDielectric::to_string() const {
  return fmt::format("ThinDielectric[eta={}, specular_reflectance={}, specular_transmittance={}]", eta_,
                     refl_->to_string(), trans_->to_string());
}

void ThinDielectric::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

float ThinDielectric::reflectance(float cos_theta) const {
  float r = fresnel_dielectric(std::abs(cos_theta), eta_);
  return r < 1.f ? 2.f * r / (1.f + r) : 1.f;
}

BSDFRef make_thin_dielectric(float int_ior, float ext_ior, TextureRef specular_reflectance,
                             TextureRef specular_transmittance) {
  if (!specular_reflectance || !specular_transmittance)
    fail("thindielectric: the '{}' texture is missing",
         !specular_reflectance ? "specular_reflectance" : "specular_transmittance");
  if (!(int_ior > 0.f) || !(ext_ior > 0.f) || !std::isfinite(int_ior) || !std::isfinite(ext_ior))
    fail("thindielectric: int_ior and ext_ior must be positive, got {} and {}", int_ior, ext_ior);
  return std::make_shared<ThinDielectric>(int_ior / ext_ior, std::move(specular_reflectance),
                                          std::move(specular_transmittance));
}

}  // namespace ml

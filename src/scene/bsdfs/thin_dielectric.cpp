// Mitsuba's `thindielectric`: an infinitely thin pane (two parallel interfaces of relative IOR
// eta = int_ior / ext_ior) that reflects and transmits without refracting. The reflectance R of
// one interface, with all inter-reflections inside the pane summed,
//   R' = R + T^2 R (1 + R^2 + R^4 + ...) = R + (1 - R)^2 R / (1 - R^2) = 2 R / (1 + R),
// is the probability and (after division) the weight of the mirror lobe; the rest, 1 - R', goes
// straight through (wi = -wo). Both faces behave alike. f() and pdf() are zero.
// Parameters: int_ior, ext_ior, specular_reflectance, specular_transmittance.
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

namespace {

class ThinDielectric final : public BSDF {
 public:
  ThinDielectric(float eta, TextureRef refl, TextureRef trans)
      : eta_(eta), refl_(std::move(refl)), trans_(std::move(trans)) {}

  RGB f(const BSDFContext&, const Vec3&, const Vec3&) const override { return RGB(0.f); }
  float pdf(const BSDFContext&, const Vec3&, const Vec3&) const override { return 0.f; }

  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2) const override {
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

  uint32_t lobes() const override { return kLobeSpecular | kLobeReflection | kLobeTransmission; }
  RGB albedo(const BSDFContext& ctx) const override {
    float r = reflectance(1.f);
    return refl_->eval(ctx.uv) * r + trans_->eval(ctx.uv) * (1.f - r);
  }
  // Exact for f(), which is zero: both lobes are Dirac deltas.
  float max_f_cos(const BSDFContext&, const Vec3&) const override { return 0.f; }
  float max_f(const BSDFContext&, const Vec3&) const override { return 0.f; }  // f is zero: only delta lobes
  std::string to_string() const override {
    return fmt::format("ThinDielectric[eta={}, specular_reflectance={}, specular_transmittance={}]", eta_,
                       refl_->to_string(), trans_->to_string());
  }

 private:
  float reflectance(float cos_theta) const {
    float r = fresnel_dielectric(std::abs(cos_theta), eta_);
    return r < 1.f ? 2.f * r / (1.f + r) : 1.f;
  }

  float eta_;
  TextureRef refl_, trans_;
};

}  // namespace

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

// Mitsuba's `plastic`; see plastic.h.
#include "scene/bsdfs/plastic.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

namespace {

inline RGB vmax_rgb(const RGB& c, float lo) { return {std::max(c.r, lo), std::max(c.g, lo), std::max(c.b, lo)}; }

}  // namespace

Plastic::Plastic(float eta, TextureRef diffuse, TextureRef spec, bool nonlinear)
    : eta_(eta), inv_eta2_(1.f / (eta * eta)), diffuse_(std::move(diffuse)), spec_(std::move(spec)),
      nonlinear_(nonlinear) {
  fdr_int_ = float(fresnel_diffuse_reflectance(1.0 / eta));
  fdr_ext_ = float(fresnel_diffuse_reflectance(eta));
  float d = diffuse_->mean().average(), s = spec_->mean().average();
  spec_weight_ = (d + s) > 0.f ? s / (d + s) : 0.5f;
  // The largest 1 - F(mu) and (1 - F(mu)) mu over the incident cosines. Both are at mu = 1
  // while F falls with mu (relative IOR within [1 / (2 + sqrt 3), 2 + sqrt 3]); beyond, F dips
  // toward Brewster's angle and the smooth minimum is found on a fine grid (0.04 degrees;
  // the slack covers the grid's quadratic miss).
  for (int k = 0; k <= kGrid; ++k) {
    const float mu = std::cos(0.5f * kPi * float(k) / kGrid), t = 1.f - fresnel_dielectric(mu, eta_);
    max_transmit_ = std::max(max_transmit_, t);
    max_transmit_cos_ = std::max(max_transmit_cos_, t * mu);
  }
  if (max_transmit_ > 1.f - fresnel_dielectric(1.f, eta_)) max_transmit_ *= 1.f + 1e-4f;
  if (max_transmit_cos_ > 1.f - fresnel_dielectric(1.f, eta_)) max_transmit_cos_ *= 1.f + 1e-4f;
}

RGB Plastic::f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return RGB(0.f);
  float fo = fresnel_dielectric(wo.z, eta_), fi = fresnel_dielectric(wi.z, eta_);
  return base(ctx) * (kInvPi * inv_eta2_ * (1.f - fo) * (1.f - fi));
}

float Plastic::pdf(const BSDFContext&, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
  return (1.f - prob_specular(fresnel_dielectric(wo.z, eta_))) * cosine_hemisphere_pdf(wi);
}

BSDFSample Plastic::sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const {
  BSDFSample s;
  if (wo.z <= 0.f) return s;
  float fo = fresnel_dielectric(wo.z, eta_);
  float ps = prob_specular(fo);
  if (u1 < ps) {
    s.wi = reflect_local(wo);
    s.pdf = ps;
    s.weight = spec_->eval(ctx.uv) * (fo / ps);
    s.lobe = kLobeSpecular | kLobeReflection;
    return s;
  }
  s.wi = square_to_cosine_hemisphere(u2);
  if (s.wi.z <= 0.f) return BSDFSample{};
  float pd = 1.f - ps;
  s.pdf = pd * cosine_hemisphere_pdf(s.wi);
  if (!(s.pdf > 0.f)) return BSDFSample{};
  float fi = fresnel_dielectric(s.wi.z, eta_);
  s.weight = base(ctx) * (inv_eta2_ * (1.f - fo) * (1.f - fi) / pd);
  s.lobe = kLobeDiffuse | kLobeReflection;
  return s;
}

RGB Plastic::albedo(const BSDFContext& ctx) const {
  float f0 = fresnel_dielectric(1.f, eta_);
  float out = 1.f - fdr_ext_;
  return spec_->eval(ctx.uv) * f0 + base(ctx) * ((1.f - f0) * out * inv_eta2_);
}

std::string Plastic::to_string() const {
  return fmt::format("Plastic[eta={}, diffuse_reflectance={}, specular_reflectance={}, nonlinear={}]", eta_,
                     diffuse_->to_string(), spec_->to_string(), nonlinear_);
}

BSDFRef Plastic::with_textures_at(const BSDFContext& ctx) const {
  if (diffuse_->is_constant() && spec_->is_constant()) return nullptr;
  auto c = std::make_shared<Plastic>(*this);  // keeps the sampling weight from the textures' means
  c->diffuse_ = texture_at(diffuse_, ctx.uv);
  c->spec_ = texture_at(spec_, ctx.uv);
  return c;
}

void Plastic::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

float Plastic::prob_specular(float fo) const {
  float ps = fo * spec_weight_, pd = (1.f - fo) * (1.f - spec_weight_);
  return (ps + pd) > 0.f ? ps / (ps + pd) : 0.f;
}

RGB Plastic::base(const BSDFContext& ctx) const {
  RGB r = diffuse_->eval(ctx.uv);
  // (A reflectance above 1 would make the nonlinear series diverge; keep it finite.)
  if (nonlinear_) return r / vmax_rgb(RGB(1.f) - r * fdr_int_, 1e-4f);
  return r / (1.f - fdr_int_);
}

BSDFRef make_plastic(float int_ior, float ext_ior, TextureRef diffuse_reflectance, TextureRef specular_reflectance,
                     bool nonlinear) {
  if (!diffuse_reflectance || !specular_reflectance)
    fail("plastic: the '{}' texture is missing", !diffuse_reflectance ? "diffuse_reflectance" : "specular_reflectance");
  if (!(int_ior > 0.f) || !(ext_ior > 0.f) || !std::isfinite(int_ior) || !std::isfinite(ext_ior))
    fail("plastic: int_ior and ext_ior must be positive, got {} and {}", int_ior, ext_ior);
  return std::make_shared<Plastic>(int_ior / ext_ior, std::move(diffuse_reflectance), std::move(specular_reflectance),
                                   nonlinear);
}

}  // namespace ml

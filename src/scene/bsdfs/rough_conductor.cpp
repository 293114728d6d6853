// Mitsuba's `roughconductor`; see rough_conductor.h.
#include "scene/bsdfs/rough_conductor.h"

#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

RGB RoughConductor::f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return RGB(0.f);
  Vec3 h = normalize(wo + wi);
  float dg = distr_.D(h) * distr_.G(wo, wi, h);
  if (!(dg > 0.f)) return RGB(0.f);
  RGB fr = fresnel_conductor(dot(wo, h), eta_, k_);
  return spec_->eval(ctx.uv) * fr * (dg / (4.f * wo.z * wi.z));
}

float RoughConductor::pdf(const BSDFContext&, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
  Vec3 h = normalize(wo + wi);
  // pdf_visible(wo, h) / (4 wo . h) with the Jacobian of the reflection map.
  return distr_.D(h) * distr_.G1(wo, h) / (4.f * wo.z);
}

BSDFSample RoughConductor::sample(const BSDFContext& ctx, const Vec3& wo, float, Vec2 u2) const {
  BSDFSample s;
  if (wo.z <= 0.f) return s;
  Vec3 m = distr_.sample_visible(wo, u2);
  s.wi = reflect(wo, m);
  if (s.wi.z <= 0.f) return BSDFSample{};
  s.pdf = pdf(ctx, wo, s.wi);
  if (!(s.pdf > 0.f)) return BSDFSample{};
  s.weight = f(ctx, wo, s.wi) * (s.wi.z / s.pdf);
  s.lobe = kLobeGlossy | kLobeReflection;
  return s;
}

RGB RoughConductor::albedo(const BSDFContext& ctx) const { return spec_->eval(ctx.uv) * fresnel_conductor(1.f, eta_, k_); }

// Conservative: F <= 1 and G1(wi, h) <= 1 and D <= max D, so
// f cos <= tint * max_D * G1(wo) / (4 cos_o); tight (up to G1(wi)) at normal incidence.
float RoughConductor::max_f_cos(const BSDFContext& ctx, const Vec3& wo) const {
  if (wo.z <= 0.f) return 0.f;
  return spec_->eval(ctx.uv).max_component() * distr_.max_D() * distr_.G1(wo, Vec3(0, 0, 1)) / (4.f * wo.z);
}
// The same with D bounded beyond angle / 2 (Microfacet::max_D_beyond).
float RoughConductor::max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
  if (wo.z <= 0.f) return 0.f;
  return spec_->eval(ctx.uv).max_component() * distr_.max_D_beyond(0.5f * angle) * distr_.G1(wo, Vec3(0, 0, 1)) /
         (4.f * wo.z);
}
// The same with D bounded beyond theta_h itself (max_f_cos_off_mirror is this at angle / 2,
// since a direction `angle` off the mirror has its half vector at least angle / 2 off n).
float RoughConductor::max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const {
  return max_f_cos_off_mirror(ctx, wo, 2.f * theta_h);
}
// F <= 1 and the lobe's bounds (Microfacet::lobe_f_cos_bound): conservative.
float RoughConductor::max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
  if (cos_max >= 1.f) return max_f_cos(ctx, wo);
  if (!(cos_max > 0.f)) return 0.f;
  const float d = distr_.max_D_beyond(grazing_half_angle(wo.z, cos_max));
  return spec_->eval(ctx.uv).max_component() * distr_.lobe_f_cos_bound(wo, d, distr_.max_G1_below(cos_max));
}
float RoughConductor::max_f(const BSDFContext& ctx, const Vec3& wo) const {
  return spec_->eval(ctx.uv).max_component() * distr_.lobe_f_cos_bound(wo, distr_.max_D(), distr_.max_G1_over_cos());
}

std::string RoughConductor::to_string() const {
  return fmt::format("RoughConductor[distribution={}, eta=({}, {}, {}), k=({}, {}, {}), specular_reflectance={}]",
                     distr_.to_string(), eta_.r, eta_.g, eta_.b, k_.r, k_.g, k_.b, spec_->to_string());
}

BSDFRef RoughConductor::with_textures_at(const BSDFContext& ctx) const {
  if (spec_->is_constant()) return nullptr;
  auto c = std::make_shared<RoughConductor>(*this);
  c->spec_ = texture_at(spec_, ctx.uv);
  return c;
}

void RoughConductor::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

BSDFRef make_rough_conductor(MicrofacetType type, float alpha_u, float alpha_v, RGB eta, RGB k,
                             TextureRef specular_reflectance) {
  if (!specular_reflectance) fail("roughconductor: the 'specular_reflectance' texture is missing");
  if (!eta.is_finite() || !k.is_finite() || eta.has_negative() || k.has_negative())
    fail("roughconductor: eta and k must be finite and non-negative, got eta=({}, {}, {}), k=({}, {}, {})", eta.r,
         eta.g, eta.b, k.r, k.g, k.b);
  try {
    return std::make_shared<RoughConductor>(Microfacet(type, alpha_u, alpha_v), eta, k, std::move(specular_reflectance));
  } catch (const Error& e) {
    fail("roughconductor: {}", e.what());
  }
}

}  // namespace ml

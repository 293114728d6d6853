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

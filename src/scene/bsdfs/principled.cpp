// A reduced Mitsuba 3 `principled`; see principled.h.
#include "scene/bsdfs/principled.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

Principled::Principled(TextureRef base, float metallic, float roughness, float specular)
    : base_(std::move(base)),
      metallic_(metallic),
      roughness_(roughness),
      specular_(specular),
      distr_(MicrofacetType::GGX, std::max(0.001f, roughness * roughness), std::max(0.001f, roughness * roughness)) {
  float sp = specular == 0.f ? 1e-3f : specular;
  eta_ = 2.f / (1.f - std::sqrt(0.08f * sp)) - 1.f;
  prob_diffuse_ = (1.f - metallic_) / (1.f + (1.f - metallic_));
  da_ = std::make_shared<const FresnelWeightedDBound>(distr_, [this](float c) {
    return (1.f - metallic_) * fresnel_dielectric(c, eta_) + metallic_ * schlick_weight(c);
  });
}

RGB Principled::f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return RGB(0.f);
  const RGB base = base_->eval(ctx.uv);
  const Vec3 h = normalize(wo + wi);
  RGB v(0.f);
  const float dg = distr_.D(h) * distr_.G(wo, wi, h);
  if (dg > 0.f) {
    const float c = dot(wo, h);
    const float w = schlick_weight(c);
    RGB fr = RGB((1.f - metallic_) * fresnel_dielectric(c, eta_)) + metallic_ * (base + (RGB(1.f) - base) * w);
    v += fr * (dg / (4.f * wo.z * wi.z));
  }
  if (metallic_ < 1.f) {
    const float fo = schlick_weight(wo.z), fi = schlick_weight(wi.z);
    const float f_d = (1.f - 0.5f * fo) * (1.f - 0.5f * fi);
    const float cd = dot(h, wi), rr = 2.f * roughness_ * cd * cd;
    const float f_retro = rr * (fo + fi + fo * fi * (rr - 1.f));
    v += base * ((1.f - metallic_) * kInvPi * (f_d + f_retro));
  }
  return v;
}

float Principled::pdf(const BSDFContext&, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
  const Vec3 h = normalize(wo + wi);
  return (1.f - prob_diffuse_) * distr_.D(h) * distr_.G1(wo, h) / (4.f * wo.z) +
         prob_diffuse_ * cosine_hemisphere_pdf(wi);
}

BSDFSample Principled::sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const {
  BSDFSample s;
  if (wo.z <= 0.f) return s;
  uint32_t lobe;
  if (u1 < prob_diffuse_) {
    s.wi = square_to_cosine_hemisphere(u2);
    lobe = kLobeDiffuse | kLobeReflection;
  } else {
    s.wi = reflect(wo, distr_.sample_visible(wo, u2));
    lobe = kLobeGlossy | kLobeReflection;
  }
  if (s.wi.z <= 0.f) return BSDFSample{};
  s.pdf = pdf(ctx, wo, s.wi);
  if (!(s.pdf > 0.f)) return BSDFSample{};
  s.weight = f(ctx, wo, s.wi) * (s.wi.z / s.pdf);
  s.lobe = lobe;
  return s;
}

RGB Principled::albedo(const BSDFContext& ctx) const {
  const RGB base = base_->eval(ctx.uv);
  const float f0 = fresnel_dielectric(1.f, eta_);
  return metallic_ * base + (1.f - metallic_) * (RGB(f0) + (1.f - f0) * base);
}

std::string Principled::to_string() const {
  return fmt::format("Principled[base_color={}, metallic={}, roughness={}, specular={} (eta={})]",
                     base_->to_string(), metallic_, roughness_, specular_, eta_);
}

BSDFRef Principled::with_textures_at(const BSDFContext& ctx) const {
  if (base_->is_constant()) return nullptr;
  auto c = std::make_shared<Principled>(*this);  // shares the D F table (da_)
  c->base_ = texture_at(base_, ctx.uv);
  return c;
}

void Principled::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

BSDFRef make_principled(TextureRef base_color, float metallic, float roughness, float specular) {
  if (!base_color) fail("principled: the 'base_color' texture is missing");
  if (!(metallic >= 0.f && metallic <= 1.f)) fail("principled: metallic must be in [0, 1], got {}", metallic);
  if (!(roughness >= 0.f && roughness <= 1.f)) fail("principled: roughness must be in [0, 1], got {}", roughness);
  // sqrt(0.08 specular) must stay below 1 for eta to be finite: specular < 12.5.
  if (!(specular >= 0.f && specular < 12.5f)) fail("principled: specular must be in [0, 12.5), got {}", specular);
  return std::make_shared<Principled>(std::move(base_color), metallic, roughness, specular);
}

}  // namespace ml

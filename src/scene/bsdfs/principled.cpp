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

// Conservative. Specular: F = (1 - m) F_dielectric + m (b + (1 - b) w), w the Schlick weight,
// is at most A(cos) + m b_max with A = (1 - m) F_dielectric + m w falling with cos, so
// D F <= [D A] + m b_max D: the first bounded jointly (FresnelWeightedDBound), the second with
// max_D_beyond; G1(wi) <= 1. Diffuse: with F_o fixed, f_d <= 1 - F_o / 2 and f_retro is
// increasing in F_i and R_r <= 2 roughness, so f_retro <= 2 r (1 + 2 r F_o); cos_i <= 1.
// The bounds are added.
float Principled::max_f_cos(const BSDFContext& ctx, const Vec3& wo) const {
  return wo.z > 0.f ? specular_f_cos(ctx, wo, 0.f, 1.f) + diffuse_f(ctx, wo) : 0.f;
}

// As max_f_cos with h beyond angle / 2.
float Principled::max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
  return wo.z > 0.f ? specular_f_cos(ctx, wo, 0.5f * angle, 1.f) + diffuse_f(ctx, wo) : 0.f;
}

// The specular lobe with h beyond grazing_half_angle and G1(wi) <= max_G1_below(cos_max); the
// diffuse bound on f times cos_max: conservative.
float Principled::max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
  if (cos_max >= 1.f) return max_f_cos(ctx, wo);
  if (wo.z <= 0.f || !(cos_max > 0.f)) return 0.f;
  return specular_f_cos(ctx, wo, grazing_half_angle(wo.z, cos_max), distr_.max_G1_below(cos_max)) +
         diffuse_f(ctx, wo) * cos_max;
}

// f: G1(wi) / cos_i <= Microfacet::max_G1_over_cos.
float Principled::max_f(const BSDFContext& ctx, const Vec3& wo) const {
  return wo.z > 0.f ? specular_f_cos(ctx, wo, 0.f, distr_.max_G1_over_cos()) + diffuse_f(ctx, wo) : 0.f;
}

// The diffuse part's bound on f and the specular lobe alone.
float Principled::max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const {
  return wo.z > 0.f ? diffuse_f(ctx, wo) : 0.f;
}

float Principled::max_lobe_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
  return wo.z > 0.f ? specular_f_cos(ctx, wo, 0.5f * angle, 1.f) : 0.f;
}

float Principled::max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const {
  return wo.z > 0.f ? specular_f_cos(ctx, wo, theta_h, 1.f) : 0.f;
}

float Principled::specular_f_cos(const BSDFContext& ctx, const Vec3& wo, float theta_h, float g1_wi) const {
  // The joint bound, or F <= (1 - m) + m max(1, b_max) where that is smaller (grazing wo: F -> 1).
  const float b_max = base_->eval(ctx.uv).max_component(), d = distr_.max_D_beyond(theta_h);
  const float df = std::min((*da_)(wo.z, theta_h) + metallic_ * b_max * d,
                            ((1.f - metallic_) + metallic_ * std::max(1.f, b_max)) * d);
  return distr_.lobe_f_cos_bound(wo, df, g1_wi);
}

float Principled::diffuse_f(const BSDFContext& ctx, const Vec3& wo) const {
  const float fo = schlick_weight(wo.z), r2 = 2.f * roughness_;
  return (1.f - metallic_) * base_->eval(ctx.uv).max_component() * kInvPi * ((1.f - 0.5f * fo) + r2 * (1.f + r2 * fo));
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

// Mitsuba's `roughplastic`; see rough_plastic.h.
#include "scene/bsdfs/rough_plastic.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/sampling.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"
#include "scene/bsdfs/sample_util.h"
#include "scene/bsdfs/fresnel.h"

namespace ml {

namespace {

inline RGB vmax_rgb(const RGB& c, float lo) { return {std::max(c.r, lo), std::max(c.g, lo), std::max(c.b, lo)}; }

}  // namespace

RoughPlastic::RoughPlastic(Microfacet distr, float eta, TextureRef diffuse, TextureRef spec, bool nonlinear)
    : distr_(distr), eta_(eta), inv_eta2_(1.f / (eta * eta)), diffuse_(std::move(diffuse)), spec_(std::move(spec)),
      nonlinear_(nonlinear) {
  float d = diffuse_->mean().average(), s = spec_->mean().average();
  spec_weight_ = (d + s) > 0.f ? s / (d + s) : 0.5f;
  // Tables of the coating's transmittance from outside and its internal reflectance.
  std::array<float, kTableRes> internal;
  for (int i = 0; i < kTableRes; ++i) {
    float mu = float(i) / float(kTableRes - 1);
    // Resolutions keep the quadrature error below ~1e-3 (external, smooth in m) and ~4e-3
    // (internal, where total internal reflection makes F discontinuous); their build cost
    // is in bench/RESULTS.md, "Figures from source comments".
    transmittance_[size_t(i)] = 1.f - microfacet_dielectric_albedo(distr_, mu, eta_, 24);
    internal[size_t(i)] = microfacet_dielectric_albedo(distr_, mu, 1.f / eta_, 32);
  }
  // 2 * integral_0^1 R_int(mu) mu dmu, trapezoidal on the table's nodes.
  double sum = 0;
  for (int i = 0; i + 1 < kTableRes; ++i) {
    double m0 = double(i) / (kTableRes - 1), m1 = double(i + 1) / (kTableRes - 1);
    sum += 0.5 * (internal[size_t(i)] * m0 + internal[size_t(i + 1)] * m1) * (m1 - m0);
  }
  internal_reflectance_ = float(2 * sum);
  // F D bounded together: the Fresnel factor at the lobe's peak (~0.04 at normal incidence
  // for eta 1.5), not F <= 1.
  df_ = std::make_shared<const FresnelWeightedDBound>(distr_, [this](float c) { return fresnel_dielectric(c, eta_); });
}

RGB RoughPlastic::f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return RGB(0.f);
  RGB v = base(ctx) * (kInvPi * inv_eta2_ * transmittance(wo.z) * transmittance(wi.z));
  Vec3 h = normalize(wo + wi);
  float dg = distr_.D(h) * distr_.G(wo, wi, h);
  if (dg > 0.f) v += spec_->eval(ctx.uv) * (fresnel_dielectric(dot(wo, h), eta_) * dg / (4.f * wo.z * wi.z));
  return v;
}

float RoughPlastic::pdf(const BSDFContext&, const Vec3& wo, const Vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
  float ps = prob_specular(wo.z);
  Vec3 h = normalize(wo + wi);
  return ps * distr_.D(h) * distr_.G1(wo, h) / (4.f * wo.z) + (1.f - ps) * cosine_hemisphere_pdf(wi);
}

BSDFSample RoughPlastic::sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const {
  BSDFSample s;
  if (wo.z <= 0.f) return s;
  uint32_t lobe;
  if (u1 < prob_specular(wo.z)) {
    s.wi = reflect(wo, distr_.sample_visible(wo, u2));
    lobe = kLobeGlossy | kLobeReflection;
  } else {
    s.wi = square_to_cosine_hemisphere(u2);
    lobe = kLobeDiffuse | kLobeReflection;
  }
  return finish_mixture_sample(*this, ctx, wo, s.wi, lobe);
}

RGB RoughPlastic::albedo(const BSDFContext& ctx) const {
  float t1 = transmittance(1.f);
  double mean_t = 0;
  for (int i = 0; i + 1 < kTableRes; ++i) {
    double m0 = double(i) / (kTableRes - 1), m1 = double(i + 1) / (kTableRes - 1);
    mean_t += (transmittance_[size_t(i)] * m0 + transmittance_[size_t(i + 1)] * m1) * (m1 - m0);
  }
  return spec_->eval(ctx.uv) * (1.f - t1) + base(ctx) * (t1 * float(mean_t) * inv_eta2_);
}

std::string RoughPlastic::to_string() const {
  return fmt::format("RoughPlastic[distribution={}, eta={}, diffuse_reflectance={}, specular_reflectance={}, nonlinear={}]",
                     distr_.to_string(), eta_, diffuse_->to_string(), spec_->to_string(), nonlinear_);
}

BSDFRef RoughPlastic::with_textures_at(const BSDFContext& ctx) const {
  if (diffuse_->is_constant() && spec_->is_constant()) return nullptr;
  auto c = std::make_shared<RoughPlastic>(*this);  // shares the D F table (df_)
  c->diffuse_ = texture_at(diffuse_, ctx.uv);
  c->spec_ = texture_at(spec_, ctx.uv);
  return c;
}

void RoughPlastic::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

float RoughPlastic::transmittance(float mu) const {
  float x = std::clamp(mu, 0.f, 1.f) * float(kTableRes - 1);
  int i = std::min(int(x), kTableRes - 2);
  float w = x - float(i);
  return (1.f - w) * transmittance_[size_t(i)] + w * transmittance_[size_t(i + 1)];
}

float RoughPlastic::prob_specular(float cos_o) const {
  float t = transmittance(cos_o);
  float ps = (1.f - t) * spec_weight_, pd = t * (1.f - spec_weight_);
  return (ps + pd) > 0.f ? ps / (ps + pd) : 0.f;
}

RGB RoughPlastic::base(const BSDFContext& ctx) const {
  RGB r = diffuse_->eval(ctx.uv);
  if (nonlinear_) return r / vmax_rgb(RGB(1.f) - r * internal_reflectance_, 1e-4f);
  return r / (1.f - internal_reflectance_);
}

BSDFRef make_rough_plastic(MicrofacetType type, float alpha, float int_ior, float ext_ior, TextureRef diffuse_reflectance,
                           TextureRef specular_reflectance, bool nonlinear) {
  if (!diffuse_reflectance || !specular_reflectance)
    fail("roughplastic: the '{}' texture is missing",
         !diffuse_reflectance ? "diffuse_reflectance" : "specular_reflectance");
  if (!(int_ior > 0.f) || !(ext_ior > 0.f) || !std::isfinite(int_ior) || !std::isfinite(ext_ior))
    fail("roughplastic: int_ior and ext_ior must be positive, got {} and {}", int_ior, ext_ior);
  try {
    return std::make_shared<RoughPlastic>(Microfacet(type, alpha, alpha), int_ior / ext_ior,
                                          std::move(diffuse_reflectance), std::move(specular_reflectance), nonlinear);
  } catch (const Error& e) {
    fail("roughplastic: {}", e.what());
  }
}

}  // namespace ml

// Material bounds of the microfacet BSDFs: rough conductor, rough plastic and principled, from
// the distribution's bounds on D and G1 (scene/bsdfs/microfacet.h: max_D, max_D_beyond,
// max_G1_below, max_G1_over_cos, lobe_f_cos_bound, FresnelWeightedDBound).
#include <algorithm>

#include "manylight/evaluate/material_bounds/bounds_detail.h"
#include "scene/bsdfs/fresnel.h"
#include "scene/bsdfs/microfacet.h"
#include "scene/bsdfs/principled.h"
#include "scene/bsdfs/rough_conductor.h"
#include "scene/bsdfs/rough_plastic.h"

namespace ml::material_bounds_detail {

namespace {

class RoughConductorBounds : public BoundDefaults<RoughConductorBounds> {
 public:
  explicit RoughConductorBounds(const RoughConductor& bsdf)
      : distr_(bsdf.distribution()), spec_(bsdf.specular_reflectance()) {}

  // Conservative: F <= 1 and G1(wi, h) <= 1 and D <= max D, so
  // f cos <= tint * max_D * G1(wo) / (4 cos_o); tight (up to G1(wi)) at normal incidence.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const {
    if (wo.z <= 0.f) return 0.f;
    return spec_->eval(ctx.uv).max_component() * distr_.max_D() * distr_.G1(wo, Vec3(0, 0, 1)) / (4.f * wo.z);
  }
  // The same with D bounded beyond angle / 2 (Microfacet::max_D_beyond).
  float max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    if (wo.z <= 0.f) return 0.f;
    return spec_->eval(ctx.uv).max_component() * distr_.max_D_beyond(0.5f * angle) * distr_.G1(wo, Vec3(0, 0, 1)) /
           (4.f * wo.z);
  }
  // The same with D bounded beyond theta_h itself (max_f_cos_off_mirror is this at angle / 2,
  // since a direction `angle` off the mirror has its half vector at least angle / 2 off n).
  float max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const {
    return max_f_cos_off_mirror(ctx, wo, 2.f * theta_h);
  }
  // F <= 1 and the lobe's bounds (Microfacet::lobe_f_cos_bound): conservative.
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    if (cos_max >= 1.f) return max_f_cos(ctx, wo);
    if (!(cos_max > 0.f)) return 0.f;
    const float d = distr_.max_D_beyond(grazing_half_angle(wo.z, cos_max));
    return spec_->eval(ctx.uv).max_component() * distr_.lobe_f_cos_bound(wo, d, distr_.max_G1_below(cos_max));
  }
  float max_f(const BSDFContext& ctx, const Vec3& wo) const {
    return spec_->eval(ctx.uv).max_component() * distr_.lobe_f_cos_bound(wo, distr_.max_D(), distr_.max_G1_over_cos());
  }

 private:
  const Microfacet& distr_;
  const TextureRef& spec_;
};

class RoughPlasticBounds : public BoundDefaults<RoughPlasticBounds> {
 public:
  explicit RoughPlasticBounds(const RoughPlastic& bsdf)
      : bsdf_(bsdf), distr_(bsdf.distribution()), spec_(bsdf.specular_reflectance()), inv_eta2_(bsdf.inv_eta2()),
        df_(&bsdf.fresnel_d_bound()) {}

  // Conservative: the glossy part is bounded with G1(wi) <= 1 and F D <= df_ (the Fresnel
  // factor at the peak of D, ~0.04 at normal incidence for eta 1.5, instead of F <= 1); the
  // diffuse part with T(cos_i) cos_i <= 1. Both bounds are added.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const {
    if (wo.z <= 0.f) return 0.f;
    return glossy_f_cos(ctx, wo, 0.f, 1.f) + diffuse_f(ctx, wo);
  }
  // The glossy part with h beyond angle / 2; the diffuse part as above.
  float max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    if (wo.z <= 0.f) return 0.f;
    return glossy_f_cos(ctx, wo, 0.5f * angle, 1.f) + diffuse_f(ctx, wo);
  }
  // The diffuse part (T(cos_i) <= 1) and the glossy part alone.
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const {
    return wo.z > 0.f ? diffuse_f(ctx, wo) : 0.f;
  }
  float max_lobe_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    return wo.z > 0.f ? glossy_f_cos(ctx, wo, 0.5f * angle, 1.f) : 0.f;
  }
  // The glossy part with h beyond theta_h.
  float max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const {
    return wo.z > 0.f ? glossy_f_cos(ctx, wo, theta_h, 1.f) : 0.f;
  }
  // The glossy part with h beyond grazing_half_angle and G1(wi) <= max_G1_below(cos_max), the
  // diffuse part with T(cos_i) <= 1 and cos_i <= cos_max: conservative.
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    if (cos_max >= 1.f) return max_f_cos(ctx, wo);
    if (wo.z <= 0.f || !(cos_max > 0.f)) return 0.f;
    return glossy_f_cos(ctx, wo, grazing_half_angle(wo.z, cos_max), distr_.max_G1_below(cos_max)) +
           diffuse_f(ctx, wo) * cos_max;
  }
  // f: G1(wi) / cos_i <= Microfacet::max_G1_over_cos.
  float max_f(const BSDFContext& ctx, const Vec3& wo) const {
    if (wo.z <= 0.f) return 0.f;
    return glossy_f_cos(ctx, wo, 0.f, distr_.max_G1_over_cos()) + diffuse_f(ctx, wo);
  }

 private:
  // The glossy part's f cos_i bound with h beyond theta_h and G1(wi) <= g1_wi.
  float glossy_f_cos(const BSDFContext& ctx, const Vec3& wo, float theta_h, float g1_wi) const {
    return spec_->eval(ctx.uv).max_component() * distr_.lobe_f_cos_bound(wo, (*df_)(wo.z, theta_h), g1_wi);
  }
  // Upper bound of the diffuse part's f for this wo (T(cos_i) <= 1).
  float diffuse_f(const BSDFContext& ctx, const Vec3& wo) const {
    return base(ctx).max_component() * kInvPi * inv_eta2_ * transmittance(wo.z);
  }
  RGB base(const BSDFContext& ctx) const { return bsdf_.base(ctx); }
  float transmittance(float mu) const { return bsdf_.transmittance(mu); }

  const RoughPlastic& bsdf_;
  const Microfacet& distr_;
  const TextureRef& spec_;
  float inv_eta2_;
  const FresnelWeightedDBound* df_;  // F D bounded together (the coating's Fresnel factor)
};

class PrincipledBounds : public BoundDefaults<PrincipledBounds> {
 public:
  explicit PrincipledBounds(const Principled& bsdf)
      : base_(bsdf.base_color()), metallic_(bsdf.metallic()), roughness_(bsdf.roughness()),
        distr_(bsdf.distribution()), da_(&bsdf.fresnel_d_bound()) {}

  // Conservative. Specular: F = (1 - m) F_dielectric + m (b + (1 - b) w), w the Schlick weight,
  // is at most A(cos) + m b_max with A = (1 - m) F_dielectric + m w falling with cos, so
  // D F <= [D A] + m b_max D: the first bounded jointly (FresnelWeightedDBound), the second with
  // max_D_beyond; G1(wi) <= 1. Diffuse: with F_o fixed, f_d <= 1 - F_o / 2 and f_retro is
  // increasing in F_i and R_r <= 2 roughness, so f_retro <= 2 r (1 + 2 r F_o); cos_i <= 1.
  // The bounds are added.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const {
    return wo.z > 0.f ? specular_f_cos(ctx, wo, 0.f, 1.f) + diffuse_f(ctx, wo) : 0.f;
  }
  // As max_f_cos with h beyond angle / 2.
  float max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    return wo.z > 0.f ? specular_f_cos(ctx, wo, 0.5f * angle, 1.f) + diffuse_f(ctx, wo) : 0.f;
  }
  // The specular lobe with h beyond grazing_half_angle and G1(wi) <= max_G1_below(cos_max); the
  // diffuse bound on f times cos_max: conservative.
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    if (cos_max >= 1.f) return max_f_cos(ctx, wo);
    if (wo.z <= 0.f || !(cos_max > 0.f)) return 0.f;
    return specular_f_cos(ctx, wo, grazing_half_angle(wo.z, cos_max), distr_.max_G1_below(cos_max)) +
           diffuse_f(ctx, wo) * cos_max;
  }
  // f: G1(wi) / cos_i <= Microfacet::max_G1_over_cos.
  float max_f(const BSDFContext& ctx, const Vec3& wo) const {
    return wo.z > 0.f ? specular_f_cos(ctx, wo, 0.f, distr_.max_G1_over_cos()) + diffuse_f(ctx, wo) : 0.f;
  }
  // The diffuse part's bound on f and the specular lobe alone.
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const {
    return wo.z > 0.f ? diffuse_f(ctx, wo) : 0.f;
  }
  float max_lobe_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    return wo.z > 0.f ? specular_f_cos(ctx, wo, 0.5f * angle, 1.f) : 0.f;
  }
  float max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const {
    return wo.z > 0.f ? specular_f_cos(ctx, wo, theta_h, 1.f) : 0.f;
  }

 private:
  // The specular lobe's f cos_i bound for h at least theta_h from the normal and G1(wi) <= g1_wi.
  float specular_f_cos(const BSDFContext& ctx, const Vec3& wo, float theta_h, float g1_wi) const {
    // The joint bound, or F <= (1 - m) + m max(1, b_max) where that is smaller (grazing wo: F -> 1).
    const float b_max = base_->eval(ctx.uv).max_component(), d = distr_.max_D_beyond(theta_h);
    const float df = std::min((*da_)(wo.z, theta_h) + metallic_ * b_max * d,
                              ((1.f - metallic_) + metallic_ * std::max(1.f, b_max)) * d);
    return distr_.lobe_f_cos_bound(wo, df, g1_wi);
  }
  // An upper bound of the diffuse part's f for this wo (over every wi).
  float diffuse_f(const BSDFContext& ctx, const Vec3& wo) const {
    const float fo = schlick_weight(wo.z), r2 = 2.f * roughness_;
    return (1.f - metallic_) * base_->eval(ctx.uv).max_component() * kInvPi * ((1.f - 0.5f * fo) + r2 * (1.f + r2 * fo));
  }

  const TextureRef& base_;
  float metallic_, roughness_;
  const Microfacet& distr_;
  const FresnelWeightedDBound* da_;  // D (1 - m) F_dielectric + D m w, bounded together
};

}  // namespace

float bound(const RoughConductor& bsdf, const Query& q) { return answer(RoughConductorBounds(bsdf), q); }
float bound(const RoughPlastic& bsdf, const Query& q) { return answer(RoughPlasticBounds(bsdf), q); }
float bound(const Principled& bsdf, const Query& q) { return answer(PrincipledBounds(bsdf), q); }

}  // namespace ml::material_bounds_detail

// Mitsuba's `roughconductor`: a microfacet metal (Walter et al. 2007) with
//   f = F(wo . h) D(h) G1(wo, h) G1(wi, h) / (4 cos_o cos_i) * specular_reflectance,
// one-sided, sampled through visible normals (Mitsuba's sample_visible = true):
//   pdf = D(h) G1(wo, h) / (4 cos_o),   weight = F G1(wi, h) specular_reflectance.
// Single scattering only, so energy is lost at high roughness (Heitz et al. 2016).
// Parameters: distribution (ggx / beckmann), alpha_u, alpha_v, eta, k, specular_reflectance.
// Made by make_rough_conductor (scene/bsdfs.h).
#pragma once
#include <string>

#include "scene/bsdf.h"
#include "scene/bsdfs/microfacet.h"
#include "scene/texture.h"

namespace ml {

class RoughConductor final : public BSDF {
 public:
  RoughConductor(Microfacet distr, RGB eta, RGB k, TextureRef spec)
      : distr_(distr), eta_(eta), k_(k), spec_(std::move(spec)) {}

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return kLobeGlossy | kLobeReflection; }
  // Normal-incidence Fresnel times the tint; ignores the (few percent) single-scattering loss.
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  BSDFRef with_textures_at(const BSDFContext& ctx) const override;
  void accept(BSDFVisitor& visitor) const override;

  const Microfacet& distribution() const { return distr_; }
  const TextureRef& specular_reflectance() const { return spec_; }

  // The constructor's arguments (scene writers).
  RGB eta() const { return eta_; }
  RGB k() const { return k_; }

 private:
  Microfacet distr_;
  RGB eta_, k_;
  TextureRef spec_;
};

}  // namespace ml

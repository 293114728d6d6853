// A reduced Mitsuba 3 `principled` (Burley 2012/2015, "Physically Based Shading at Disney"):
// the diffuse lobe with retro-reflection and the main GGX specular lobe, one-sided; no sheen,
// clearcoat, specular transmission, flatness, anisotropy or specular tint (the loader warns).
// With those at Mitsuba's defaults (0) its model reduces to
//   f_spec = F D G / (4 cos_o cos_i),  F = (1 - metallic) F_dielectric(wo . h; eta)
//                                        + metallic Schlick(base_color, wo . h),
//   f_diff = (1 - metallic) base_color / pi (f_d + f_retro),
//   f_d = (1 - F_o / 2)(1 - F_i / 2), f_retro = R_r (F_o + F_i + F_o F_i (R_r - 1)),
//   R_r = 2 roughness (h . wi)^2, F_x = (1 - cos_x)^5,
// with GGX alpha = max(0.001, roughness^2) and eta = 2 / (1 - sqrt(0.08 specular)) - 1
// (specular = 0 is taken as 1e-3, as Mitsuba does). Sampling picks the specular lobe (visible
// normals) with weight 1 and the cosine-weighted diffuse lobe with weight 1 - metallic
// (Mitsuba's default sampling rates). The diffuse model is Burley's empirical fit and is not
// energy-conserving at grazing angles for rough surfaces.
// Parameters: base_color (texture), metallic, roughness, specular (scalars). Made by
// make_principled (scene/bsdfs.h).
#pragma once
#include <memory>
#include <string>

#include "scene/bsdf.h"
#include "scene/bsdfs/microfacet.h"
#include "scene/texture.h"

namespace ml {

class Principled final : public BSDF {
 public:
  Principled(TextureRef base, float metallic, float roughness, float specular);

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override {
    return kLobeGlossy | kLobeReflection | (metallic_ < 1.f ? uint32_t(kLobeDiffuse) : 0u);
  }
  // Normal incidence, approximately: the metal reflects base_color, the dielectric F0 plus the
  // diffuse base under it.
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  BSDFRef with_textures_at(const BSDFContext& ctx) const override;
  void accept(BSDFVisitor& visitor) const override;

  const TextureRef& base_color() const { return base_; }
  float metallic() const { return metallic_; }
  float roughness() const { return roughness_; }
  const Microfacet& distribution() const { return distr_; }
  // D times the Fresnel factor A(cos) = (1 - metallic) F_dielectric + metallic Schlick weight,
  // bounded together over the half vectors beyond an angle (FresnelWeightedDBound).
  const FresnelWeightedDBound& fresnel_d_bound() const { return *da_; }

  float specular() const { return specular_; }  // the constructor's argument (scene writers)

 private:
  TextureRef base_;
  float metallic_, roughness_, specular_;
  Microfacet distr_;
  float eta_, prob_diffuse_;
  // D (1 - m) F_dielectric + D m w, bounded together (8 KB: shared by with_textures_at's copies)
  std::shared_ptr<const FresnelWeightedDBound> da_;
};

}  // namespace ml

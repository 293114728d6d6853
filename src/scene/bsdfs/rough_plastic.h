// Mitsuba's `roughplastic`: a rough dielectric coating (microfacet reflection, relative IOR
// eta = int_ior / ext_ior) over a Lambertian base, one-sided:
//   f = s F(wo . h) D(h) G(wo, wi, h) / (4 cos_o cos_i)
//     + R' / pi * T(cos_o) T(cos_i) / eta^2,
// where T(mu) = 1 - (albedo of the rough specular lobe at mu) is the transmittance into the
// layer (tabulated at 64 cosines and interpolated linearly, as Mitsuba's
// MI_ROUGH_TRANSMITTANCE_RES table), and R' = R / (1 - Fdr) (or R / (1 - R Fdr) when
// `nonlinear`) with Fdr the hemispherically averaged internal reflectance of the rough coating
// seen from inside (2 * integral of albedo(mu, 1 / eta) mu dmu). Sampling: the glossy lobe
// through visible normals with probability proportional to (1 - T(cos_o)) * w, else
// cosine-weighted, w = mean(specular) / (mean(diffuse) + mean(specular)).
// Isotropic roughness only, as Mitsuba. Parameters: distribution, alpha, int_ior, ext_ior,
// diffuse_reflectance, specular_reflectance, nonlinear. Made by make_rough_plastic
// (scene/bsdfs.h).
#pragma once
#include <array>
#include <memory>
#include <string>

#include "scene/bsdf.h"
#include "scene/bsdfs/microfacet.h"
#include "scene/texture.h"

namespace ml {

class RoughPlastic final : public BSDF {
 public:
  RoughPlastic(Microfacet distr, float eta, TextureRef diffuse, TextureRef spec, bool nonlinear);

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return kLobeGlossy | kLobeDiffuse | kLobeReflection; }
  // At normal incidence: (1 - T(1)) s + T(1) R' (hemispherical mean of T) / eta^2.
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  BSDFRef with_textures_at(const BSDFContext& ctx) const override;
  void accept(BSDFVisitor& visitor) const override;

  const Microfacet& distribution() const { return distr_; }
  const TextureRef& specular_reflectance() const { return spec_; }
  float inv_eta2() const { return inv_eta2_; }
  // F D of the coating's lobe bounded together over the half vectors beyond an angle
  // (FresnelWeightedDBound with the dielectric Fresnel factor of eta).
  const FresnelWeightedDBound& fresnel_d_bound() const { return *df_; }
  // The base reflectance with the internal inter-reflections summed (R' above).
  RGB base(const BSDFContext& ctx) const;
  // T(mu), interpolated in the table.
  float transmittance(float mu) const;

  // The constructor's arguments (scene writers): eta = int_ior / ext_ior.
  float eta() const { return eta_; }
  const TextureRef& diffuse_reflectance() const { return diffuse_; }
  bool nonlinear() const { return nonlinear_; }

 private:
  static constexpr int kTableRes = 64;

  float prob_specular(float cos_o) const;

  Microfacet distr_;
  float eta_, inv_eta2_;
  TextureRef diffuse_, spec_;
  bool nonlinear_;
  float spec_weight_;
  std::array<float, kTableRes> transmittance_{};
  float internal_reflectance_ = 0;
  std::shared_ptr<const FresnelWeightedDBound> df_;  // 8 KB: shared by with_textures_at's copies
};

}  // namespace ml

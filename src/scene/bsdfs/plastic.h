// Mitsuba's `plastic`: a smooth dielectric coating (relative IOR eta = int_ior / ext_ior) over
// a Lambertian base, one-sided. Light is either mirror-reflected by the coating (a Dirac lobe,
// weight F(cos_o) * specular_reflectance) or refracted in, scattered by the base with internal
// reflections at the coating summed in closed form, and refracted out:
//   f_diffuse = R' / pi * (1 - F(cos_o)) (1 - F(cos_i)) / eta^2,
//   R' = R / (1 - Fdr_int)          (linear, Mitsuba's default), or
//   R' = R / (1 - R Fdr_int)        (`nonlinear`: colour shifts from repeated bounces),
// Fdr_int the diffuse Fresnel reflectance seen from inside (fresnel_diffuse_reflectance(1/eta)).
// The lobe is chosen with probability proportional to F * s and (1 - F) * (1 - s), s =
// mean(specular) / (mean(diffuse) + mean(specular)) (Mitsuba's specular_sampling_weight).
// Parameters: int_ior, ext_ior, diffuse_reflectance, specular_reflectance, nonlinear. Made by
// make_plastic (scene/bsdfs.h).
#pragma once
#include <string>

#include "scene/bsdf.h"
#include "scene/texture.h"

namespace ml {

class Plastic final : public BSDF {
 public:
  Plastic(float eta, TextureRef diffuse, TextureRef spec, bool nonlinear);

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return kLobeSpecular | kLobeDiffuse | kLobeReflection; }
  // Exact at normal incidence: F0 s + (1 - F0) R' (1 - Fdr_ext) / eta^2.
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  BSDFRef with_textures_at(const BSDFContext& ctx) const override;
  void accept(BSDFVisitor& visitor) const override;

  float eta() const { return eta_; }
  float inv_eta2() const { return inv_eta2_; }
  // The base reflectance with the internal inter-reflections summed (R' above).
  RGB base(const BSDFContext& ctx) const;
  // The largest 1 - F(mu) and (1 - F(mu)) mu over the incident cosines mu (the constructor's
  // grid, with slack where the maximum is not at mu = 1).
  float max_transmit() const { return max_transmit_; }
  float max_transmit_cos() const { return max_transmit_cos_; }

  // The constructor's arguments (scene writers).
  const TextureRef& diffuse_reflectance() const { return diffuse_; }
  const TextureRef& specular_reflectance() const { return spec_; }
  bool nonlinear() const { return nonlinear_; }

 private:
  // Probability of sampling the coating given the Fresnel reflectance at wo.
  float prob_specular(float fo) const;

  float eta_, inv_eta2_;
  TextureRef diffuse_, spec_;
  bool nonlinear_;
  float fdr_int_, fdr_ext_, spec_weight_;
  static constexpr int kGrid = 2048;
  float max_transmit_ = 0.f, max_transmit_cos_ = 0.f;  // the bounds' 1 - F factors (constructor)
};

}  // namespace ml

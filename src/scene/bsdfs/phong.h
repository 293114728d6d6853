// Mitsuba 0.6's `phong`: the energy-normalised modified Phong model (Lafortune & Willems 1994)
//   f = kd / pi + ks (n + 2) / (2 pi) cos^n(alpha),   alpha = angle(wi, reflect(wo)),
// one-sided. Sampling picks the specular lobe with probability ks_mean / (kd_mean + ks_mean)
// (luminance of the textures' means, Mitsuba's m_specularSamplingWeight) and then draws wi from
// the (n + 1) / (2 pi) cos^n lobe around the mirror direction, else cosine-weighted.
// Parameters: kd (diffuse_reflectance), ks (specular_reflectance), exponent n. Made by
// make_phong (scene/bsdfs.h).
#pragma once
#include <string>

#include "scene/bsdf.h"
#include "scene/texture.h"

namespace ml {

class Phong final : public BSDF {
 public:
  Phong(TextureRef kd, TextureRef ks, float n);

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return kLobeDiffuse | kLobeGlossy | kLobeReflection; }
  // At normal incidence the normalised lobe integrates to exactly 1 against cos, so kd + ks.
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  BSDFRef with_textures_at(const BSDFContext& ctx) const override;
  void accept(BSDFVisitor& visitor) const override;

  const TextureRef& kd() const { return kd_; }
  const TextureRef& ks() const { return ks_; }
  float exponent() const { return n_; }

 private:
  TextureRef kd_, ks_;
  float n_;
  float spec_weight_;
};

}  // namespace ml

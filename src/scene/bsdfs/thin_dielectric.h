// Mitsuba's `thindielectric`: an infinitely thin pane (two parallel interfaces of relative IOR
// eta = int_ior / ext_ior) that reflects and transmits without refracting. The reflectance R of
// one interface, with all inter-reflections inside the pane summed,
//   R' = R + T^2 R (1 + R^2 + R^4 + ...) = R + (1 - R)^2 R / (1 - R^2) = 2 R / (1 + R),
// is the probability and (after division) the weight of the mirror lobe; the rest, 1 - R', goes
// straight through (wi = -wo). Both faces behave alike. f() and pdf() are zero.
// Parameters: int_ior, ext_ior, specular_reflectance, specular_transmittance. Made by
// make_thin_dielectric (scene/bsdfs.h).
#pragma once
#include <string>

#include "scene/bsdf.h"
#include "scene/texture.h"

namespace ml {

class ThinDielectric final : public BSDF {
 public:
  ThinDielectric(float eta, TextureRef refl, TextureRef trans)
      : eta_(eta), refl_(std::move(refl)), trans_(std::move(trans)) {}

  RGB f(const BSDFContext&, const Vec3&, const Vec3&) const override { return RGB(0.f); }
  float pdf(const BSDFContext&, const Vec3&, const Vec3&) const override { return 0.f; }
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return kLobeSpecular | kLobeReflection | kLobeTransmission; }
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  void accept(BSDFVisitor& visitor) const override;

  // The constructor's arguments (scene writers): eta = int_ior / ext_ior.
  float eta() const { return eta_; }
  const TextureRef& specular_reflectance() const { return refl_; }
  const TextureRef& specular_transmittance() const { return trans_; }

 private:
  float reflectance(float cos_theta) const;

  float eta_;
  TextureRef refl_, trans_;
};

}  // namespace ml

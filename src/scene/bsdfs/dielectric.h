// Mitsuba's `dielectric`: a smooth interface between two dielectrics, relative IOR
// eta = int_ior / ext_ior, seen from both sides (wo.z < 0: the ray is inside). Two Dirac lobes:
// mirror reflection with probability F and weight specular_reflectance, and refraction by
// Snell's law with probability 1 - F and weight specular_transmittance, times
// (eta_i / eta_t)^2 in TransportMode::Radiance: radiance is compressed into the smaller solid
// angle on the denser side, importance is not (Veach 1997 Sec. 5.2; pbrt-v4, Mitsuba).
// BSDFSample::eta is the relative IOR eta_t / eta_i across the refraction (Mitsuba's eta_it;
// 1 for reflection). f() and pdf() are zero. Parameters: int_ior, ext_ior,
// specular_reflectance, specular_transmittance. Made by make_dielectric (scene/bsdfs.h).
#pragma once
#include <string>

#include "scene/bsdf.h"
#include "scene/texture.h"

namespace ml {

class Dielectric final : public BSDF {
 public:
  Dielectric(float eta, TextureRef refl, TextureRef trans)
      : eta_(eta), refl_(std::move(refl)), trans_(std::move(trans)) {}

  RGB f(const BSDFContext&, const Vec3&, const Vec3&) const override { return RGB(0.f); }
  float pdf(const BSDFContext&, const Vec3&, const Vec3&) const override { return 0.f; }
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return kLobeSpecular | kLobeReflection | kLobeTransmission; }
  // Reflected plus transmitted fraction at normal incidence from outside, without the eta^2
  // radiance scaling (a survival probability should not depend on the side).
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  void accept(BSDFVisitor& visitor) const override;

  // The constructor's arguments (scene writers): eta = int_ior / ext_ior.
  float eta() const { return eta_; }
  const TextureRef& specular_reflectance() const { return refl_; }
  const TextureRef& specular_transmittance() const { return trans_; }

 private:
  float eta_;
  TextureRef refl_, trans_;
};

}  // namespace ml

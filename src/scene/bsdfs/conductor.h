// Mitsuba's `conductor`: a smooth metal, a Dirac mirror lobe weighted by the exact conductor
// Fresnel reflectance F(cos; eta + i k) times specular_reflectance, one-sided. f() and pdf()
// are zero; sample() returns the mirror direction with pdf 1. Parameters: eta, k (complex IOR
// relative to the exterior, per RGB channel), specular_reflectance (texture). Made by
// make_conductor (scene/bsdfs.h).
#pragma once
#include <string>

#include "scene/bsdf.h"
#include "scene/texture.h"

namespace ml {

class Conductor final : public BSDF {
 public:
  Conductor(RGB eta, RGB k, TextureRef spec) : eta_(eta), k_(k), spec_(std::move(spec)) {}

  RGB f(const BSDFContext&, const Vec3&, const Vec3&) const override { return RGB(0.f); }
  float pdf(const BSDFContext&, const Vec3&, const Vec3&) const override { return 0.f; }
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return kLobeSpecular | kLobeReflection; }
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  void accept(BSDFVisitor& visitor) const override;

  // The constructor's arguments (scene writers).
  RGB eta() const { return eta_; }
  RGB k() const { return k_; }
  const TextureRef& specular_reflectance() const { return spec_; }

 private:
  RGB eta_, k_;
  TextureRef spec_;
};

}  // namespace ml

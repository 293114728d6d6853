// Lambertian reflection, Mitsuba's `diffuse`: f = reflectance / pi on the front side only
// (Mitsuba's one-sided convention; `twosided` mirrors it). Parameters: reflectance (texture).
// Made by make_diffuse (scene/bsdfs.h).
#pragma once
#include <string>

#include "scene/bsdf.h"
#include "scene/texture.h"

namespace ml {

class Diffuse final : public BSDF {
 public:
  explicit Diffuse(TextureRef r) : reflectance_(std::move(r)) {}

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return kLobeDiffuse | kLobeReflection; }
  bool is_lambertian() const override { return true; }
  RGB albedo(const BSDFContext& ctx) const override;
  std::string to_string() const override;
  void accept(BSDFVisitor& visitor) const override;

  const TextureRef& reflectance() const { return reflectance_; }

 private:
  TextureRef reflectance_;
};

}  // namespace ml

// Lambertian reflection, Mitsuba's `diffuse`: f = reflectance / pi on the front side only
// (Mitsuba's one-sided convention; `twosided` mirrors it). Parameters: reflectance (texture).
// Made by make_diffuse (scene/bsdfs.h).
#pragma once
#include <algorithm>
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
  // Exact: f cos peaks at wi = n.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const override {
    return wo.z > 0.f ? reflectance_->eval(ctx.uv).max_component() * kInvPi : 0.f;
  }
  float max_f(const BSDFContext& ctx, const Vec3& wo) const override { return max_f_cos(ctx, wo); }
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const override { return max_f_cos(ctx, wo); }
  float max_lobe_f_cos_off_mirror(const BSDFContext&, const Vec3&, float) const override { return 0.f; }
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const override {
    return max_f_cos(ctx, wo) * std::clamp(cos_max, 0.f, 1.f);
  }
  std::string to_string() const override;
  void accept(BSDFVisitor& visitor) const override;

  const TextureRef& reflectance() const { return reflectance_; }

 private:
  TextureRef reflectance_;
};

}  // namespace ml

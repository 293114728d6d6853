// Mitsuba's `twosided`: a reflection-only BSDF seen from either face. When wo is below the
// surface both directions are mirrored through the tangent plane (z -> -z) before the nested
// BSDF sees them, and sampled directions are mirrored back; a pair of directions on opposite
// sides is black, as the nested BSDF reflects only. Parameters: the nested BSDF (reflection
// only: Mitsuba refuses one with transmission, and so do we). Made by make_twosided
// (scene/bsdfs.h).
#pragma once
#include <memory>
#include <string>

#include "scene/bsdf.h"

namespace ml {

class TwoSided final : public BSDF {
 public:
  explicit TwoSided(BSDFRef inner) : inner_(std::move(inner)) {}

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override;
  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override;
  uint32_t lobes() const override { return inner_->lobes(); }
  bool is_lambertian() const override { return inner_->is_lambertian(); }
  RGB albedo(const BSDFContext& ctx) const override { return inner_->albedo(ctx); }
  std::string to_string() const override;
  BSDFRef with_textures_at(const BSDFContext& ctx) const override;
  void accept(BSDFVisitor& visitor) const override;

  // The nested BSDF, which sees both directions mirrored onto the front side.
  const BSDF& inner() const { return *inner_; }
  // w mirrored through the tangent plane (z -> -z).
  static Vec3 flip(const Vec3& w) { return Vec3(w.x, w.y, -w.z); }

 private:
  BSDFRef inner_;
};

}  // namespace ml

// Mitsuba's `twosided`: a reflection-only BSDF seen from either face. When wo is below the
// surface both directions are mirrored through the tangent plane (z -> -z) before the nested
// BSDF sees them, and sampled directions are mirrored back; a pair of directions on opposite
// sides is black, as the nested BSDF reflects only. Parameters: the nested BSDF (reflection
// only: Mitsuba refuses one with transmission, and so do we).
#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdfs.h"

namespace ml {

namespace {

inline Vec3 flip(const Vec3& w) { return Vec3(w.x, w.y, -w.z); }
// wo mirrored onto the front side, where the nested BSDF's bounds are asked.
inline Vec3 front(const Vec3& wo) { return wo.z < 0.f ? flip(wo) : wo; }

class TwoSided final : public BSDF {
 public:
  explicit TwoSided(BSDFRef inner) : inner_(std::move(inner)) {}

  RGB f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override {
    if (wo.z * wi.z <= 0.f) return RGB(0.f);
    return wo.z < 0.f ? inner_->f(ctx, flip(wo), flip(wi)) : inner_->f(ctx, wo, wi);
  }

  float pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const override {
    if (wo.z * wi.z <= 0.f) return 0.f;
    return wo.z < 0.f ? inner_->pdf(ctx, flip(wo), flip(wi)) : inner_->pdf(ctx, wo, wi);
  }

  BSDFSample sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const override {
    if (wo.z >= 0.f) return inner_->sample(ctx, wo, u1, u2);
    BSDFSample s = inner_->sample(ctx, flip(wo), u1, u2);
    s.wi = flip(s.wi);
    return s;
  }

  uint32_t lobes() const override { return inner_->lobes(); }
  bool is_lambertian() const override { return inner_->is_lambertian(); }
  RGB albedo(const BSDFContext& ctx) const override { return inner_->albedo(ctx); }
  // As tight as the nested BSDF's bound.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const override {
    return inner_->max_f_cos(ctx, front(wo));
  }
  float max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const override {
    return inner_->max_f_cos_off_mirror(ctx, front(wo), angle);
  }
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const override {
    return inner_->max_lambert_part(ctx, front(wo));
  }
  float max_lobe_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const override {
    return inner_->max_lobe_f_cos_off_mirror(ctx, front(wo), angle);
  }
  float max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const override {
    return inner_->max_lobe_f_cos_half_angle(ctx, front(wo), theta_h);
  }
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const override {
    return inner_->max_f_cos_grazing(ctx, front(wo), cos_max);
  }
  float max_f(const BSDFContext& ctx, const Vec3& wo) const override {
    return inner_->max_f(ctx, front(wo));
  }
  std::string to_string() const override { return fmt::format("TwoSided[{}]", inner_->to_string()); }
  BSDFRef with_textures_at(const BSDFContext& ctx) const override {
    BSDFRef inner = inner_->with_textures_at(ctx);
    return inner ? std::make_shared<TwoSided>(std::move(inner)) : nullptr;
  }

 private:
  BSDFRef inner_;
};

}  // namespace

BSDFRef make_twosided(BSDFRef inner) {
  if (!inner) fail("twosided: the nested BSDF is missing");
  if (inner->lobes() & kLobeTransmission)
    fail("twosided: the nested BSDF must reflect only, but {} transmits", inner->to_string());
  return std::make_shared<TwoSided>(std::move(inner));
}

}  // namespace ml

// Mitsuba's `twosided`; see twosided.h.
#include "scene/bsdfs/twosided.h"

#include <fmt/format.h>

#include "core/error.h"
#include "scene/bsdf_visitor.h"
#include "scene/bsdfs.h"

namespace ml {

RGB TwoSided::f(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const {
  if (wo.z * wi.z <= 0.f) return RGB(0.f);
  return wo.z < 0.f ? inner_->f(ctx, flip(wo), flip(wi)) : inner_->f(ctx, wo, wi);
}

float TwoSided::pdf(const BSDFContext& ctx, const Vec3& wo, const Vec3& wi) const {
  if (wo.z * wi.z <= 0.f) return 0.f;
  return wo.z < 0.f ? inner_->pdf(ctx, flip(wo), flip(wi)) : inner_->pdf(ctx, wo, wi);
}

BSDFSample TwoSided::sample(const BSDFContext& ctx, const Vec3& wo, float u1, Vec2 u2) const {
  if (wo.z >= 0.f) return inner_->sample(ctx, wo, u1, u2);
  BSDFSample s = inner_->sample(ctx, flip(wo), u1, u2);
  s.wi = flip(s.wi);
  return s;
}

std::string TwoSided::to_string() const { return fmt::format("TwoSided[{}]", inner_->to_string()); }

BSDFRef TwoSided::with_textures_at(const BSDFContext& ctx) const {
  BSDFRef inner = inner_->with_textures_at(ctx);
  return inner ? std::make_shared<TwoSided>(std::move(inner)) : nullptr;
}

void TwoSided::accept(BSDFVisitor& visitor) const { visitor.visit(*this); }

BSDFRef make_twosided(BSDFRef inner) {
  if (!inner) fail("twosided: the nested BSDF is missing");
  if (inner->lobes() & kLobeTransmission)
    fail("twosided: the nested BSDF must reflect only, but {} transmits", inner->to_string());
  return std::make_shared<TwoSided>(std::move(inner));
}

}  // namespace ml

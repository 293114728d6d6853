// Material bounds of `twosided`: the nested BSDF's bounds for wo mirrored onto the front side,
// where the nested BSDF sees both directions (scene/bsdfs/twosided.h).
#include "manylight/evaluate/material_bounds.h"
#include "manylight/evaluate/material_bounds/bounds_detail.h"
#include "scene/bsdfs/twosided.h"

namespace ml::material_bounds_detail {

namespace {

// wo mirrored onto the front side, where the nested BSDF's bounds are asked.
inline Vec3 front(const Vec3& wo) { return wo.z < 0.f ? TwoSided::flip(wo) : wo; }

// As tight as the nested BSDF's bound.
class TwoSidedBounds : public BoundDefaults<TwoSidedBounds> {
 public:
  explicit TwoSidedBounds(const TwoSided& bsdf) : inner_(bsdf.inner()) {}

  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const { return ml::max_f_cos(inner_, ctx, front(wo)); }
  float max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    return ml::max_f_cos_off_mirror(inner_, ctx, front(wo), angle);
  }
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const {
    return ml::max_lambert_part(inner_, ctx, front(wo));
  }
  float max_lobe_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    return ml::max_lobe_f_cos_off_mirror(inner_, ctx, front(wo), angle);
  }
  float max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const {
    return ml::max_lobe_f_cos_half_angle(inner_, ctx, front(wo), theta_h);
  }
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    return ml::max_f_cos_grazing(inner_, ctx, front(wo), cos_max);
  }
  float max_f(const BSDFContext& ctx, const Vec3& wo) const { return ml::max_f(inner_, ctx, front(wo)); }

 private:
  const BSDF& inner_;
};

}  // namespace

float bound(const TwoSided& bsdf, const Query& q) { return answer(TwoSidedBounds(bsdf), q); }

}  // namespace ml::material_bounds_detail

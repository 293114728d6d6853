// The inside of material_bounds.h: the query that a visitor carries to the bounds of a BSDF's
// concrete class, the defaults those bounds fall back on, and one entry point per class (each
// defined in the file of its family: delta.cpp, diffuse.cpp, phong.cpp, microfacet.cpp,
// twosided.cpp).
#pragma once
#include <cmath>

#include "core/vec.h"
#include "scene/bsdf.h"
#include "scene/bsdf_visitor.h"

namespace ml::material_bounds_detail {

enum class Bound { FCos, FCosOffMirror, LambertPart, LobeFCosOffMirror, LobeFCosHalfAngle, FCosGrazing, F };

// One bound asked of one BSDF. arg: the angle off the mirror (FCosOffMirror,
// LobeFCosOffMirror), theta_h (LobeFCosHalfAngle) or cos_max (FCosGrazing); unused otherwise.
struct Query {
  Bound bound;
  const BSDFContext& ctx;
  const Vec3& wo;
  float arg;
};

// The bounds of one BSDF class derive from BoundDefaults<themselves> and define max_f_cos and
// whichever others they tighten; the rest fall back, through the class's own bounds, on looser
// ones that hold for any argument (material_bounds.h says which).
template <class Bounds>
class BoundDefaults {
 public:
  float max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    (void)angle;
    return self().max_f_cos(ctx, wo);
  }
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const {
    (void)ctx, (void)wo;
    return 0.f;
  }
  float max_lobe_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    return self().max_f_cos_off_mirror(ctx, wo, angle);
  }
  float max_lobe_f_cos_half_angle(const BSDFContext& ctx, const Vec3& wo, float theta_h) const {
    (void)theta_h;
    return self().max_lobe_f_cos_off_mirror(ctx, wo, 0.f);
  }
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    (void)cos_max;
    return self().max_f_cos(ctx, wo);
  }
  float max_f(const BSDFContext& ctx, const Vec3& wo) const {
    (void)ctx, (void)wo;
    return INFINITY;
  }

 private:
  const Bounds& self() const { return static_cast<const Bounds&>(*this); }
};

// The queried bound of a class's bounds.
template <class Bounds>
float answer(const Bounds& b, const Query& q) {
  switch (q.bound) {
    case Bound::FCos: return b.max_f_cos(q.ctx, q.wo);
    case Bound::FCosOffMirror: return b.max_f_cos_off_mirror(q.ctx, q.wo, q.arg);
    case Bound::LambertPart: return b.max_lambert_part(q.ctx, q.wo);
    case Bound::LobeFCosOffMirror: return b.max_lobe_f_cos_off_mirror(q.ctx, q.wo, q.arg);
    case Bound::LobeFCosHalfAngle: return b.max_lobe_f_cos_half_angle(q.ctx, q.wo, q.arg);
    case Bound::FCosGrazing: return b.max_f_cos_grazing(q.ctx, q.wo, q.arg);
    case Bound::F: return b.max_f(q.ctx, q.wo);
  }
  return INFINITY;  // not reached: every Bound is handled above
}

float bound(const Conductor& bsdf, const Query& q);
float bound(const Dielectric& bsdf, const Query& q);
float bound(const ThinDielectric& bsdf, const Query& q);
float bound(const Diffuse& bsdf, const Query& q);
float bound(const Plastic& bsdf, const Query& q);
float bound(const Phong& bsdf, const Query& q);
float bound(const RoughConductor& bsdf, const Query& q);
float bound(const RoughPlastic& bsdf, const Query& q);
float bound(const Principled& bsdf, const Query& q);
float bound(const TwoSided& bsdf, const Query& q);

}  // namespace ml::material_bounds_detail

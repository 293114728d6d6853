// The material bounds' entry points (material_bounds.h): each hands its query to the bounds of
// the BSDF's concrete class through BSDF::accept.
#include "manylight/evaluate/material_bounds.h"

#include "manylight/evaluate/material_bounds/bounds_detail.h"

namespace ml {

namespace {

using material_bounds_detail::Bound;
using material_bounds_detail::Query;

class BoundVisitor final : public BSDFVisitor {
 public:
  explicit BoundVisitor(const Query& q) : q_(q) {}
  void visit(const Conductor& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const Dielectric& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const Diffuse& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const Phong& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const Plastic& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const Principled& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const RoughConductor& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const RoughPlastic& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const ThinDielectric& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  void visit(const TwoSided& bsdf) override { result_ = material_bounds_detail::bound(bsdf, q_); }
  float result() const { return result_; }

 private:
  const Query& q_;
  float result_ = 0.f;
};

float ask(const BSDF& bsdf, const Query& q) {
  BoundVisitor visitor(q);
  bsdf.accept(visitor);
  return visitor.result();
}

}  // namespace

float max_f_cos(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo) {
  return ask(bsdf, Query{Bound::FCos, ctx, wo, 0.f});
}

float max_f_cos_off_mirror(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo, float angle) {
  return ask(bsdf, Query{Bound::FCosOffMirror, ctx, wo, angle});
}

float max_lambert_part(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo) {
  return ask(bsdf, Query{Bound::LambertPart, ctx, wo, 0.f});
}

float max_lobe_f_cos_off_mirror(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo, float angle) {
  return ask(bsdf, Query{Bound::LobeFCosOffMirror, ctx, wo, angle});
}

float max_lobe_f_cos_half_angle(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo, float theta_h) {
  return ask(bsdf, Query{Bound::LobeFCosHalfAngle, ctx, wo, theta_h});
}

float max_f_cos_grazing(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo, float cos_max) {
  return ask(bsdf, Query{Bound::FCosGrazing, ctx, wo, cos_max});
}

float max_f(const BSDF& bsdf, const BSDFContext& ctx, const Vec3& wo) {
  return ask(bsdf, Query{Bound::F, ctx, wo, 0.f});
}

}  // namespace ml

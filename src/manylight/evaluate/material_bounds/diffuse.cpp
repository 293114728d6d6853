// Material bounds of the BSDFs whose f is a Lambertian base only: diffuse, and plastic (its
// smooth coating is a Dirac lobe, not part of f).
#include <algorithm>

#include "manylight/evaluate/material_bounds/bounds_detail.h"
#include "scene/bsdfs/diffuse.h"
#include "scene/bsdfs/fresnel.h"
#include "scene/bsdfs/plastic.h"

namespace ml::material_bounds_detail {

namespace {

class DiffuseBounds : public BoundDefaults<DiffuseBounds> {
 public:
  explicit DiffuseBounds(const Diffuse& bsdf) : reflectance_(bsdf.reflectance()) {}

  // Exact: f cos peaks at wi = n.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const {
    return wo.z > 0.f ? reflectance_->eval(ctx.uv).max_component() * kInvPi : 0.f;
  }
  float max_f(const BSDFContext& ctx, const Vec3& wo) const { return max_f_cos(ctx, wo); }
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const { return max_f_cos(ctx, wo); }
  float max_lobe_f_cos_off_mirror(const BSDFContext&, const Vec3&, float) const { return 0.f; }
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    return max_f_cos(ctx, wo) * std::clamp(cos_max, 0.f, 1.f);
  }

 private:
  const TextureRef& reflectance_;
};

class PlasticBounds : public BoundDefaults<PlasticBounds> {
 public:
  explicit PlasticBounds(const Plastic& bsdf)
      : bsdf_(bsdf), eta_(bsdf.eta()), inv_eta2_(bsdf.inv_eta2()), max_transmit_(bsdf.max_transmit()),
        max_transmit_cos_(bsdf.max_transmit_cos()) {}

  // f() is the diffuse part only (the Dirac coating is not part of it): exact to the grid, at
  // wi = n for the usual IORs.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const { return diffuse_f(ctx, wo) * max_transmit_cos_; }
  // f is the diffuse base only (the coating is a Dirac lobe): all of it is the Lambertian part,
  // whose coefficient must bound f itself.
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const { return max_f(ctx, wo); }
  float max_lobe_f_cos_off_mirror(const BSDFContext&, const Vec3&, float) const { return 0.f; }
  float max_f(const BSDFContext& ctx, const Vec3& wo) const { return diffuse_f(ctx, wo) * max_transmit_; }
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    return std::min(max_f_cos(ctx, wo), max_f(ctx, wo) * std::clamp(cos_max, 0.f, 1.f));
  }

 private:
  // f / (1 - F(cos_i)) for this wo.
  float diffuse_f(const BSDFContext& ctx, const Vec3& wo) const {
    if (wo.z <= 0.f) return 0.f;
    return base(ctx).max_component() * kInvPi * inv_eta2_ * (1.f - fresnel_dielectric(wo.z, eta_));
  }
  RGB base(const BSDFContext& ctx) const { return bsdf_.base(ctx); }

  const Plastic& bsdf_;
  float eta_, inv_eta2_;
  float max_transmit_, max_transmit_cos_;  // the bounds' 1 - F factors (Plastic's constructor)
};

}  // namespace

float bound(const Diffuse& bsdf, const Query& q) { return answer(DiffuseBounds(bsdf), q); }
float bound(const Plastic& bsdf, const Query& q) { return answer(PlasticBounds(bsdf), q); }

}  // namespace ml::material_bounds_detail

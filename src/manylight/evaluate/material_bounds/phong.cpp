// Material bounds of the modified Phong BSDF (scene/bsdfs/phong.h).
#include <algorithm>
#include <cmath>

#include "manylight/evaluate/material_bounds/bounds_detail.h"
#include "scene/bsdfs/phong.h"

namespace ml::material_bounds_detail {

namespace {

class PhongBounds : public BoundDefaults<PhongBounds> {
 public:
  explicit PhongBounds(const Phong& bsdf) : kd_(bsdf.kd()), ks_(bsdf.ks()), n_(bsdf.exponent()) {}

  // Exact (to 1e-4 relative). For a given angle d between wi and the mirror direction wr, cos(wi)
  // is largest on the great circle from wr to the normal, so the maximum of
  //   cos(theta_r - d) (kd / pi + ks (n + 2) / (2 pi) cos^n d),   d in [0, theta_r]
  // is the maximum over the whole hemisphere; it is found per channel by a scan and a
  // golden-section refinement of the best bracket.
  float max_f_cos(const BSDFContext& ctx, const Vec3& wo) const {
    if (wo.z <= 0.f) return 0.f;
    RGB kd = kd_->eval(ctx.uv), ks = ks_->eval(ctx.uv);
    const double theta_r = std::acos(std::min(1.0, double(wo.z)));
    double best = 0;
    for (int c = 0; c < 3; ++c) {
      if (c > 0 && kd[c] == kd[c - 1] && ks[c] == ks[c - 1]) continue;
      const double a = kd[c] * double(kInvPi), b = ks[c] * (n_ + 2.0) * double(kInv2Pi);
      auto g = [&](double d) { return std::cos(theta_r - d) * (a + b * std::pow(std::cos(d), double(n_))); };
      constexpr int kScan = 64;
      int arg = 0;
      double gmax = -1;
      for (int i = 0; i <= kScan; ++i) {
        double v = g(theta_r * i / kScan);
        if (v > gmax) gmax = v, arg = i;
      }
      double lo = theta_r * std::max(arg - 1, 0) / kScan, hi = theta_r * std::min(arg + 1, kScan) / kScan;
      const double phi = 0.6180339887498949;
      double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo), g1 = g(x1), g2 = g(x2);
      for (int it = 0; it < 40; ++it) {
        if (g1 > g2) hi = x2, x2 = x1, g2 = g1, x1 = hi - phi * (hi - lo), g1 = g(x1);
        else lo = x1, x1 = x2, g1 = g2, x2 = lo + phi * (hi - lo), g2 = g(x2);
      }
      best = std::max({best, gmax, g1, g2});
    }
    return float(best * (1 + 1e-4));
  }
  // Off the mirror direction by at least `angle`: cos(wi) <= 1 and the lobe is at most
  // cos^n(angle) of its peak. Not clamped to the exact max_f_cos (its scan is costly, and
  // callers take the smaller of the two).
  float max_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    if (wo.z <= 0.f) return 0.f;
    if (!(angle > 0.f)) return max_f_cos(ctx, wo);
    return max_lambert_part(ctx, wo) + max_lobe_f_cos_off_mirror(ctx, wo, angle);
  }
  // kd / pi, and the lobe at `angle` off its peak (cos_i <= 1).
  float max_lambert_part(const BSDFContext& ctx, const Vec3& wo) const {
    return wo.z > 0.f ? kd_->eval(ctx.uv).max_component() * kInvPi * (1.f + 1e-4f) : 0.f;
  }
  float max_lobe_f_cos_off_mirror(const BSDFContext& ctx, const Vec3& wo, float angle) const {
    return wo.z > 0.f ? ks_->eval(ctx.uv).max_component() * lobe_at(angle) * (1.f + 1e-4f) : 0.f;
  }
  // A wi with cos_i <= cos_max is at least theta_max - theta_o off the mirror direction, so
  // f cos_i <= cos_max (kd / pi + ks (n + 2) / (2 pi) cos^n(theta_max - theta_o)).
  float max_f_cos_grazing(const BSDFContext& ctx, const Vec3& wo, float cos_max) const {
    if (cos_max >= 1.f || wo.z <= 0.f) return max_f_cos(ctx, wo);
    if (!(cos_max > 0.f)) return 0.f;
    const float off = (std::acos(cos_max) - std::acos(std::min(1.f, wo.z))) * (1.f - 1e-4f);
    return (max_lambert_part(ctx, wo) + max_lobe_f_cos_off_mirror(ctx, wo, off)) * cos_max;
  }
  // Exact: the lobe's peak plus the diffuse part.
  float max_f(const BSDFContext& ctx, const Vec3& wo) const {
    return wo.z > 0.f ? max_lambert_part(ctx, wo) + max_lobe_f_cos_off_mirror(ctx, wo, 0.f) : 0.f;
  }

 private:
  // The normalised lobe (n + 2) / (2 pi) cos^n at `angle` from the mirror direction (its peak
  // for angle <= 0, zero from pi / 2 on).
  float lobe_at(float angle) const {
    const float a = std::max(0.f, angle);
    return a < 0.5f * kPi ? (n_ + 2.f) * kInv2Pi * std::pow(std::cos(a), n_) : 0.f;
  }
  const TextureRef& kd_;
  const TextureRef& ks_;
  float n_;
};

}  // namespace

float bound(const Phong& bsdf, const Query& q) { return answer(PhongBounds(bsdf), q); }

}  // namespace ml::material_bounds_detail

// Microfacet normal distributions (GGX / Trowbridge-Reitz and Beckmann), anisotropic with
// roughness alpha_u along the local x axis and alpha_v along y, following Mitsuba 3's
// render/microfacet.h: D, the Smith masking term G1 with the separable G = G1(wo) G1(wi), and
// importance sampling of the distribution of visible normals with its pdf
//   D_wo(m) = G1(wo, m) max(0, wo . m) D(m) / cos(wo)          (Heitz 2014, Eq. 2).
// GGX visible normals are sampled with Heitz's 2018 hemisphere method ("Sampling the GGX
// Distribution of Visible Normals", JCGT 7(4)); Beckmann has no such closed form, so it uses
// the stretch / sample-slope / unstretch scheme of Heitz and d'Eon 2014 with Jakob's improved
// inversion of the Beckmann slope CDF (as pbrt-v3 and Mitsuba do). Both use the exact Smith
// Lambda of their distribution, so the sampled density equals pdf_visible().
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/vec.h"
#include "scene/bsdfs.h"

namespace ml {

class Microfacet {
 public:
  // alpha < 1e-4 is clamped there: below it, D overflows float for near-normal half vectors.
  Microfacet(MicrofacetType type, float alpha_u, float alpha_v);

  MicrofacetType type() const { return type_; }
  float alpha_u() const { return ax_; }
  float alpha_v() const { return ay_; }
  bool is_anisotropic() const { return ax_ != ay_; }

  // Microfacet normal density (per unit projected area); zero for m below the surface.
  float D(const Vec3& m) const;
  // Smith's Lambda for direction w (independent of the microfacet normal).
  float lambda(const Vec3& w) const;
  // Masking of w by microfacets of normal m: 1 / (1 + Lambda), zero when w sees the back of m.
  float G1(const Vec3& w, const Vec3& m) const;
  // Separable shadowing-masking, as Mitsuba (not pbrt-v4's height-correlated form).
  float G(const Vec3& wo, const Vec3& wi, const Vec3& m) const { return G1(wo, m) * G1(wi, m); }

  // A visible normal for wo (wo.z > 0), distributed as pdf_visible(wo, .).
  Vec3 sample_visible(const Vec3& wo, Vec2 u) const;
  float pdf_visible(const Vec3& wo, const Vec3& m) const;

  // The largest value D takes over all normals (for Lightcuts' material bounds).
  float max_D() const;
  // The largest value D takes over the normals at least theta_h radians from the z axis: a
  // reflection lobe off its mirror direction by `angle` has a half vector at least angle / 2
  // from the normal (reflection about m is 2-Lipschitz in m), so its D is at most this.
  float max_D_beyond(float theta_h) const;
  // Upper bound of G1(w) over the directions with w.z <= cos_max (G1 grows with w.z and falls
  // with the projected roughness, so it is G1 at cos_max along the axis of the smaller alpha).
  float max_G1_below(float cos_max) const;
  // Upper bound of G1(w) / w.z over all w: finite, since G1 falls like w.z at grazing.
  float max_G1_over_cos() const { return max_g1_over_cos_; }
  // The reflection lobe's f cos_i, F D(h) G1(wo) G1(wi) / (4 cos_o), bounded from a bound `df`
  // of F D over the half vectors in question and a bound `g1_wi` of G1(wi) (0 for wo below the
  // surface). For example f cos_i over all wi: df = max_D() (F <= 1), g1_wi = 1; over the wi
  // with cos_i <= c: df = max_D_beyond(grazing_half_angle(cos_o, c)), g1_wi = max_G1_below(c);
  // f itself: g1_wi = max_G1_over_cos().
  float lobe_f_cos_bound(const Vec3& wo, float df, float g1_wi) const {
    return wo.z > 0.f ? df * G1(wo, Vec3(0, 0, 1)) * g1_wi / (4.f * wo.z) : 0.f;
  }
  std::string to_string() const;

 private:
  float max_g1_over_cos_ = 0;
  MicrofacetType type_;
  float ax_, ay_;
};

// Upper bound of D(h) F(wo . h) over the h at least theta_h from the normal, for a Fresnel
// factor F(cos) (dielectric Fresnel, Schlick weights, their non-negative mixtures). The angle
// between wo and h is at most theta_o + theta(h), so on a cell of theta_o (its largest angle
// taken) and an interval [theta_a, theta_b] of theta(h): D F <= max_D_beyond(theta_a)
// Fmax(theta_o + theta_b), Fmax(t) the largest F(cos t') over t' <= t. (F is not monotone in
// general: dielectric Fresnel above a relative IOR of 2 + sqrt(3) dips below its value at
// normal incidence toward Brewster's angle before rising to 1. Its maxima on [0, t] are at the
// ends, which Fmax takes exactly: F at t, and a running maximum over a 0.18-degree grid below.)
// The table holds, per cell, the largest of these over the intervals from j on; a query reads
// the cell and the interval its angles fall in. Conservative; tight to a cell (2.8 degrees of
// theta_o, 1.4 of theta_h).
class FresnelWeightedDBound {
 public:
  FresnelWeightedDBound() = default;
  template <class Fresnel>
  FresnelWeightedDBound(const Microfacet& distr, Fresnel fresnel) {
    // below[k]: the largest F over the grid angles k' * kFineStep, k' <= k.
    std::array<float, kFine + 1> below{};
    for (int k = 0; k <= kFine; ++k)
      below[size_t(k)] = std::max(k > 0 ? below[size_t(k - 1)] : 0.f, fresnel(std::cos(float(k) * kFineStep)));
    auto fresnel_max = [&](float theta) {
      const int k = std::clamp(int(theta / kFineStep), 0, kFine);
      return std::max(below[size_t(k)], fresnel(std::max(0.f, std::cos(theta))));
    };
    for (int i = 0; i < kPolar; ++i) {
      float run = 0.f;
      for (int j = kHalf - 1; j >= 0; --j) {
        const float theta = std::min(0.5f * kPi, float(i + 1) * kPolarStep + float(j + 1) * kHalfStep);
        run = std::max(run, distr.max_D_beyond(float(j) * kHalfStep) * fresnel_max(theta));
        table_[size_t(i * kHalf + j)] = run * (1.f + 1e-4f);
      }
    }
  }
  float operator()(float cos_o, float theta_h) const {
    const int i = std::clamp(int(std::acos(std::clamp(cos_o, 0.f, 1.f)) / kPolarStep), 0, kPolar - 1);
    const int j = std::clamp(int(std::max(0.f, theta_h) / kHalfStep), 0, kHalf - 1);
    return table_[size_t(i * kHalf + j)];
  }

 private:
  static constexpr int kPolar = 32, kHalf = 64, kFine = 512;
  static constexpr float kPolarStep = 0.5f * kPi / kPolar, kHalfStep = 0.5f * kPi / kHalf,
                         kFineStep = 0.5f * kPi / kFine;
  std::array<float, kPolar * kHalf> table_{};
};

// The smallest angle between the normal and the half vector of wo (cosine cos_o) and any wi
// with cos(wi) <= cos_max: (theta_max - theta_o) / 2 when positive (the half vector's polar
// angle is at least half the difference of the two polar angles), else 0.
float grazing_half_angle(float cos_o, float cos_max);

// Directional albedo of the microfacet reflection lobe of a dielectric interface (relative IOR
// eta, Fresnel-weighted, G-masked), for incident cosine mu: E over visible normals m of
// F(wo . m) G1(wi, m), on a stratified grid of res x res visible-normal samples. What
// roughplastic's transmittance tables are made of (Mitsuba's eval_reflectance).
float microfacet_dielectric_albedo(const Microfacet& distr, float mu, float eta, int res = 40);

// Inverse error function (Giles 2012 initial guess refined by Newton steps in double).
double erfinv(double y);

}  // namespace ml

// Shared helpers of the BSDF tests (test_bsdfs.cpp, test_bsdfs_energy.cpp).
#pragma once
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "chi2.h"
#include "core/rng.h"
#include "core/sampling.h"
#include "scene/bsdfs.h"

namespace ml::bsdf_test {

inline TextureRef C(float v) { return constant_texture(RGB(v)); }
inline TextureRef C(float r, float g, float b) { return constant_texture(RGB(r, g, b)); }

inline Vec3 dir(float theta_deg, float phi_deg) {
  float t = theta_deg * kPi / 180.f, p = phi_deg * kPi / 180.f;
  return Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
}

inline Vec3 random_dir(PCG32& rng) { return square_to_uniform_sphere({rng.next_float(), rng.next_float()}); }

inline BSDFSample draw(const BSDF& b, const BSDFContext& ctx, const Vec3& wo, PCG32& rng) {
  float u1 = rng.next_float();
  Vec2 u2(rng.next_float(), rng.next_float());
  return b.sample(ctx, wo, u1, u2);
}

// Gold-like complex IOR (Mitsuba's "Au" preset, roughly, at R, G, B).
inline const RGB kGoldEta(0.143f, 0.374f, 1.442f), kGoldK(3.983f, 2.385f, 1.603f);

// Reflection-only BSDFs covering every reflection model, for the symmetric / one-sided checks.
inline std::vector<std::pair<std::string, BSDFRef>> reflection_bsdfs() {
  using MT = MicrofacetType;
  return {
      {"diffuse", make_diffuse(C(0.6f))},
      {"phong", make_phong(C(0.3f), C(0.5f), 40.f)},
      {"roughconductor ggx aniso", make_rough_conductor(MT::GGX, 0.2f, 0.5f, kGoldEta, kGoldK, C(0.9f))},
      {"roughconductor beckmann", make_rough_conductor(MT::Beckmann, 0.3f, 0.3f, kGoldEta, kGoldK, C(1.f))},
      {"plastic", make_plastic(1.5f, 1.f, C(0.5f), C(1.f), false)},
      {"plastic nonlinear", make_plastic(1.5f, 1.f, C(0.7f, 0.2f, 0.1f), C(1.f), true)},
      {"roughplastic", make_rough_plastic(MT::GGX, 0.3f, 1.5f, 1.f, C(0.5f), C(1.f), false)},
      {"principled", make_principled(C(0.7f, 0.5f, 0.2f), 0.3f, 0.4f, 0.5f)},
  };
}

// reflection_bsdfs() and the narrow, anisotropic, eta < 1 and two-sided glossy lobes that the
// bound tests (max_f_cos, off-mirror, grazing, max_f) also sample.
inline std::vector<std::pair<std::string, BSDFRef>> glossy_bound_bsdfs() {
  using MT = MicrofacetType;
  auto all = reflection_bsdfs();
  all.push_back({"roughconductor ggx 0.02", make_rough_conductor(MT::GGX, 0.02f, 0.02f, RGB(0.f), RGB(1.f), C(1.f))});
  all.push_back({"roughconductor ggx 0.05", make_rough_conductor(MT::GGX, 0.05f, 0.05f, RGB(0.2f), RGB(3.f), C(1.f))});
  all.push_back({"roughconductor ggx 0.1", make_rough_conductor(MT::GGX, 0.1f, 0.1f, RGB(0.2f), RGB(3.f), C(1.f))});
  all.push_back({"roughconductor beckmann 0.05x0.2",
                 make_rough_conductor(MT::Beckmann, 0.05f, 0.2f, RGB(0.2f), RGB(3.f), C(1.f))});
  all.push_back({"principled r=1", make_principled(C(1.f), 0.f, 1.f, 0.5f)});
  all.push_back({"principled r=0.2", make_principled(C(0.8f), 0.5f, 0.2f, 0.5f)});
  all.push_back({"principled r=0.2 metal", make_principled(C(0.8f), 0.9f, 0.2f, 0.5f)});
  all.push_back({"roughplastic beckmann 0.05", make_rough_plastic(MT::Beckmann, 0.05f, 1.5f, 1.f, C(0.2f), C(1.f), false)});
  all.push_back({"roughplastic beckmann 0.1", make_rough_plastic(MT::Beckmann, 0.1f, 1.5f, 1.f, C(0.5f), C(1.f), true)});
  all.push_back({"roughplastic eta<1", make_rough_plastic(MT::GGX, 0.08f, 1.f, 1.5f, C(0.5f), C(1.f), false)});
  // Relative IORs beyond 2 + sqrt(3), where the dielectric Fresnel factor dips below its
  // normal-incidence value before rising to 1 (bounds may not take it as monotone).
  all.push_back({"plastic eta=10", make_plastic(10.f, 1.f, C(0.5f), C(1.f), false)});
  all.push_back({"roughplastic ggx 0.1 eta=9", make_rough_plastic(MT::GGX, 0.1f, 9.f, 1.f, C(0.2f), C(1.f), false)});
  all.push_back({"principled specular=8", make_principled(C(0.f), 0.f, 0.3f, 8.f)});
  all.push_back({"twosided roughplastic", make_twosided(make_rough_plastic(MT::GGX, 0.1f, 1.5f, 1.f, C(0.5f), C(1.f), true))});
  return all;
}

// White furnace: E[weight] over sample() is the albedo (integral of f cos, delta lobes
// included) for the given wo.
struct Furnace {
  double mean = 0, sigma = 0;
};

inline Furnace furnace(const BSDF& b, const Vec3& wo, int n = 60000, TransportMode mode = TransportMode::Radiance) {
  BSDFContext ctx;
  ctx.mode = mode;
  PCG32 rng(99, 5);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    // Stratify the lobe choice and the first direction dimension.
    float u1 = (float(i) + rng.next_float()) / float(n);
    BSDFSample s = b.sample(ctx, wo, u1, {rng.next_float(), rng.next_float()});
    double w = s.valid() ? s.weight.average() : 0.0;
    sum += w;
    sum2 += w * w;
  }
  Furnace f;
  f.mean = sum / n;
  f.sigma = std::sqrt(std::max(0.0, sum2 / n - f.mean * f.mean) / n);
  return f;
}

// The albedo by quadrature of f() cos over the hemisphere (independent of sample()).
inline double quadrature_albedo(const BSDF& b, const Vec3& wo) {
  BSDFContext ctx;
  chi2::PdfFn fc = [&](const Vec3& wi) { return double(b.f(ctx, wo, wi).average()) * std::abs(wi.z); };
  const double side = wo.z >= 0 ? 0 : kPi / 2;  // integrate over wo's hemisphere
  double total = 0;
  for (int it = 0; it < 6; ++it)
    for (int ip = 0; ip < 12; ++ip)
      total += chi2::integrate_cell(fc, side + it * kPi / 12, side + (it + 1) * kPi / 12, ip * kPi / 6,
                                    (ip + 1) * kPi / 6, 1e-6, 6);
  return total;
}

}  // namespace ml::bsdf_test

// BSDF energy tests (suites BsdfFurnace, BsdfBounds): white-furnace albedos (exactly 1 for the
// energy-conserving models, <= 1 and equal to the quadrature of f cos for the lossy ones),
// dielectric radiance scaling, max_f_cos as an upper bound (exact for diffuse and Phong) and
// albedo() against the furnace.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bsdf_test_util.h"
#include "manylight/evaluate/material_bounds.h"
#include "scene/bsdfs.h"

namespace ml {
namespace {

using namespace bsdf_test;

// ---------------------------------------------------------------------------------------------
// White furnace: E[weight] over sample() is the albedo (integral of f cos, delta lobes
// included) for the given wo.

const float kFurnaceAngles[] = {0.f, 30.f, 60.f, 80.f, 89.f};

// Models that conserve energy exactly: the estimate is 1 for every wo.
TEST(BsdfFurnace, EnergyConservingModelsReflectEverything) {
  struct Case { std::string name; BSDFRef b; TransportMode mode = TransportMode::Radiance; bool below = false; };
  std::vector<Case> cases = {
      {"diffuse", make_diffuse(C(1.f))},
      {"twosided diffuse, back face", make_twosided(make_diffuse(C(1.f))), TransportMode::Radiance, true},
      {"conductor eta=0 k=1", make_conductor(RGB(0.f), RGB(1.f), C(1.f))},
      {"conductor k huge", make_conductor(RGB(1.f), RGB(1e4f), C(1.f))},
      {"plastic R=1", make_plastic(1.5f, 1.f, C(1.f), C(1.f), false)},
      {"plastic R=1 nonlinear", make_plastic(1.49f, 1.000277f, C(1.f), C(1.f), true)},
      {"dielectric importance, outside", make_dielectric(1.5f, 1.f, C(1.f), C(1.f)), TransportMode::Importance},
      {"dielectric importance, inside", make_dielectric(1.5f, 1.f, C(1.f), C(1.f)), TransportMode::Importance, true},
      {"dielectric eta=1 radiance", make_dielectric(1.33f, 1.33f, C(1.f), C(1.f))},
      {"thin dielectric", make_thin_dielectric(1.5f, 1.f, C(1.f), C(1.f))},
      {"thin dielectric, back face", make_thin_dielectric(1.5f, 1.f, C(1.f), C(1.f)), TransportMode::Radiance, true},
  };
  for (const Case& c : cases)
    for (float th : kFurnaceAngles) {
      Vec3 wo = dir(c.below ? 180.f - th : th, 25.f);
      Furnace f = furnace(*c.b, wo, 60000, c.mode);
      EXPECT_NEAR(f.mean, 1.0, 4 * f.sigma + 2e-3) << c.name << " theta_o=" << th;
    }
}


// Microfacet and Phong models lose energy (single scattering; the part of a glossy lobe below
// the horizon); they must never create it. The loss is what the model predicts: sample()'s
// estimate equals the quadrature of f() cos. Measured albedos (for the record):
//   phong ks=1 n=10:          1.000 (0 deg), 0.87 (30), 0.50 (60), 0.23 (80): a normalised
//                             Phong lobe about the mirror direction is cut by the horizon and
//                             weighted by cos(theta_i) ~ cos(theta_o).
//   GGX conductor alpha 0.1:  0.988 (0), 0.97 (60), 0.89 (80); alpha 0.5: 0.69 (0), 0.75 (80);
//                             alpha 1: 0.30 (0), 0.52 (80). GGX's long tail sends 1 - 1/(1 +
//                             alpha^2) of the normals past 45 deg, reflecting below the horizon
//                             at normal incidence; the separable Smith G masks the rest (Heitz
//                             et al. 2016 report the same single-scattering loss).
//   Beckmann alpha 0.1:       1.000 (0-60), 0.94 (80); alpha (0.6, 0.15): 0.90-0.97.
//   roughplastic R=1 (Mitsuba's model with tabulated transmittance): GGX 0.1: 0.94;
//                             Beckmann 0.5: 0.77-0.80 (the rough coating's internal reflectance
//                             is lower than the smooth Fdr, so fewer inter-reflections).
//   principled metal r=0.3:   0.99 (0), 0.90 (80).
TEST(BsdfFurnace, LossyModelsNeverExceedOne) {
  using MT = MicrofacetType;
  struct Case { std::string name; BSDFRef b; double normal_lo; };
  // normal_lo: the lowest acceptable albedo at theta_o = 0 (a loose check that the loss is not
  // far beyond what the model predicts).
  std::vector<Case> cases = {
      {"phong ks=1 n=10", make_phong(C(0.f), C(1.f), 10.f), 0.999},
      {"phong kd=ks=0.5 n=50", make_phong(C(0.5f), C(0.5f), 50.f), 0.999},
      {"roughconductor ggx 0.1", make_rough_conductor(MT::GGX, 0.1f, 0.1f, RGB(0.f), RGB(1.f), C(1.f)), 0.98},
      {"roughconductor ggx 0.5", make_rough_conductor(MT::GGX, 0.5f, 0.5f, RGB(0.f), RGB(1.f), C(1.f)), 0.6},
      {"roughconductor ggx 1.0", make_rough_conductor(MT::GGX, 1.0f, 1.0f, RGB(0.f), RGB(1.f), C(1.f)), 0.25},
      {"roughconductor beckmann 0.1", make_rough_conductor(MT::Beckmann, 0.1f, 0.1f, RGB(0.f), RGB(1.f), C(1.f)), 0.995},
      {"roughconductor beckmann 0.6x0.15", make_rough_conductor(MT::Beckmann, 0.6f, 0.15f, RGB(0.f), RGB(1.f), C(1.f)), 0.9},
      {"roughplastic ggx 0.1 R=1", make_rough_plastic(MT::GGX, 0.1f, 1.5f, 1.f, C(1.f), C(1.f), false), 0.9},
      {"roughplastic beckmann 0.5 R=1", make_rough_plastic(MT::Beckmann, 0.5f, 1.5f, 1.f, C(1.f), C(1.f), true), 0.7},
      {"principled metal r=0.3", make_principled(C(1.f), 1.f, 0.3f, 0.5f), 0.98},
  };
  for (const Case& c : cases)
    for (float th : kFurnaceAngles) {
      Vec3 wo = dir(th, 25.f);
      Furnace f = furnace(*c.b, wo);
      std::printf("  furnace %-34s theta_o=%4.0f  albedo=%.4f +- %.4f\n", c.name.c_str(), th, f.mean, f.sigma);
      EXPECT_LE(f.mean, 1.0 + 4 * f.sigma + 2e-3) << c.name << " theta_o=" << th;
      if (th == 0.f) {
        EXPECT_GE(f.mean, c.normal_lo) << c.name;
      }
      if (th == 0.f || th == 80.f) {
        double q = quadrature_albedo(*c.b, wo);
        EXPECT_NEAR(f.mean, q, 4 * f.sigma + 5e-3) << c.name << " theta_o=" << th << ": sample() and f() disagree";
      }
    }
}

// Mitsuba's principled adds the specular lobe on top of Burley's diffuse without coupling the
// two (no (1 - F) on the diffuse), so with base_color 1 the sum exceeds 1, most at grazing wo
// where the coating's Fresnel reflectance is large: measured 1.04 (0 deg), 1.08 (60), 1.16 (80),
// 1.19 (89) for roughness 0.5. That is the model, not a bug. What must hold: the specular lobe
// alone (base_color 0) never exceeds 1; the diffuse lobe alone (specular 0: eta ~ 1.02, so F is
// negligible up to 60 deg) stays <= 1 for roughness 0 and within a few percent of 1 for
// roughness 1 (measured 1.03-1.06: the retro-reflection term of the empirical fit adds energy);
// the sum exceeds the specular lobe's albedo by at most the diffuse lobe's (< 1.1); and sample()
// agrees with f() (quadrature).
TEST(BsdfFurnace, PrincipledLobesBounded) {
  BSDFRef spec_only = make_principled(C(0.f), 0.f, 0.5f, 0.5f);
  BSDFRef diffuse_smooth = make_principled(C(1.f), 0.f, 0.f, 0.f), diffuse_rough = make_principled(C(1.f), 0.f, 1.f, 0.f);
  BSDFRef both = make_principled(C(1.f), 0.f, 0.5f, 0.5f);
  for (float th : kFurnaceAngles) {
    Vec3 wo = dir(th, 10.f);
    Furnace fs = furnace(*spec_only, wo), fd0 = furnace(*diffuse_smooth, wo), fd1 = furnace(*diffuse_rough, wo);
    Furnace fb = furnace(*both, wo);
    std::printf("  furnace principled theta_o=%4.0f  specular %.4f, diffuse r=0 %.4f, r=1 %.4f, both r=0.5 %.4f\n", th,
                fs.mean, fd0.mean, fd1.mean, fb.mean);
    EXPECT_LE(fs.mean, 1.0 + 4 * fs.sigma + 2e-3) << "theta_o=" << th;
    EXPECT_LE(fb.mean, fs.mean + 1.1) << "theta_o=" << th;
    if (th <= 60.f) {
      EXPECT_LE(fd0.mean, 1.0 + 4 * fd0.sigma + 2e-3) << "theta_o=" << th;
      EXPECT_GE(fd0.mean, 0.95) << "theta_o=" << th;
      EXPECT_LE(fd1.mean, 1.1) << "theta_o=" << th;
    }
    if (th == 30.f || th == 80.f) {
      EXPECT_NEAR(fb.mean, quadrature_albedo(*both, wo), 4 * fb.sigma + 5e-3) << "theta_o=" << th;
    }
  }
}

TEST(BsdfFurnace, DielectricRadianceScaling) {
  // Radiance mode: entering glass the transmitted weight is 1 / eta^2, leaving it eta^2.
  BSDFRef glass = make_dielectric(1.5f, 1.f, C(1.f), C(1.f));
  BSDFContext ctx;
  BSDFSample in = glass->sample(ctx, dir(20, 0), 0.999f, {0.5f, 0.5f});
  ASSERT_TRUE(in.lobe & kLobeTransmission);
  EXPECT_NEAR(in.weight.r, 1 / 2.25f, 1e-5f);
  EXPECT_NEAR(in.eta, 1.5f, 1e-6f);
  BSDFSample out = glass->sample(ctx, dir(160, 0), 0.999f, {0.5f, 0.5f});
  ASSERT_TRUE(out.lobe & kLobeTransmission);
  EXPECT_NEAR(out.weight.r, 2.25f, 1e-4f);
  EXPECT_NEAR(out.eta, 1 / 1.5f, 1e-6f);
  ctx.mode = TransportMode::Importance;
  EXPECT_NEAR(glass->sample(ctx, dir(20, 0), 0.999f, {0.5f, 0.5f}).weight.r, 1.f, 1e-6f);
  // pdf of the chosen lobes sums to 1.
  BSDFContext c2;
  float r = glass->sample(c2, dir(50, 0), 0.f, {}).pdf, t = glass->sample(c2, dir(50, 0), 0.9999f, {}).pdf;
  EXPECT_NEAR(r + t, 1.f, 1e-6f);
}

// ---------------------------------------------------------------------------------------------
// max_f_cos bounds and albedo().

TEST(BsdfBounds, MaxFCosIsAnUpperBound) {
  BSDFContext ctx;
  PCG32 rng(21, 22);
  auto all = glossy_bound_bsdfs();
  for (auto& [name, b] : all)
    for (float th : {0.f, 30.f, 60.f, 85.f}) {
      Vec3 wo = dir(th, 15.f);
      float bound = max_f_cos(*b, ctx, wo), seen = 0;
      // Random directions plus the sampler's (which find narrow peaks).
      for (int i = 0; i < 20000; ++i) {
        Vec3 wi = (i & 1) ? random_dir(rng) : draw(*b, ctx, wo, rng).wi;
        if (length_squared(wi) == 0.f) continue;
        seen = std::max(seen, b->f(ctx, wo, wi).max_component() * std::abs(wi.z));
      }
      // The peak at exactly the mirror direction / normal, too.
      for (Vec3 wi : {Vec3(0, 0, 1), Vec3(-wo.x, -wo.y, wo.z)}) seen = std::max(seen, b->f(ctx, wo, wi).max_component() * wi.z);
      EXPECT_LE(seen, bound * 1.0001f) << name << " theta_o=" << th;
      EXPECT_GT(bound, 0.f) << name;
    }
}

TEST(BsdfBounds, OffMirrorBoundHoldsAndIsTighterForGlossyLobes) {
  // f cos over the directions at least `angle` from the mirror direction of wo, by random
  // directions, the sampler's and a dense ring at exactly `angle` (where the maximum sits for
  // lobes that fall off from the mirror), against max_f_cos_off_mirror.
  BSDFContext ctx;
  PCG32 rng(31, 32);
  auto all = glossy_bound_bsdfs();
  size_t tighter = 0, with_lambert = 0;
  for (auto& [name, b] : all)
    for (float th : {0.f, 30.f, 60.f, 85.f})
      for (float angle_deg : {0.f, 6.f, 10.f, 25.f, 50.f, 60.f}) {
        const float angle = angle_deg * kPi / 180.f;
        Vec3 wo = dir(th, 15.f);
        const Vec3 mirror(-wo.x, -wo.y, wo.z);
        const float bound = max_f_cos_off_mirror(*b, ctx, wo, angle);
        // The split bound: f |cos| <= A |cos| + B.
        const float lambert = max_lambert_part(*b, ctx, wo), lobe = max_lobe_f_cos_off_mirror(*b, ctx, wo, angle);
        float seen = 0, split_excess = 0;
        auto look = [&](const Vec3& wi) {
          if (!(length_squared(wi) > 0.f) || dot(wi, mirror) > std::cos(angle)) return;
          const float fc = b->f(ctx, wo, wi).max_component() * std::abs(wi.z);
          seen = std::max(seen, fc);
          split_excess = std::max(split_excess, fc - (lambert * std::abs(wi.z) + lobe) * 1.0001f - 1e-7f);
        };
        for (int i = 0; i < 20000; ++i) look((i & 1) ? random_dir(rng) : draw(*b, ctx, wo, rng).wi);
        Frame f = Frame::from_normal(mirror);
        for (int k = 0; k < 720; ++k) {
          float phi = 2.f * kPi * float(k) / 720.f, a = angle * 1.0001f;
          look(f.to_world(Vec3(std::cos(phi) * std::sin(a), std::sin(phi) * std::sin(a), std::cos(a))));
        }
        EXPECT_LE(seen, bound * 1.0001f + 1e-7f) << name << " theta_o=" << th << " angle=" << angle_deg;
        EXPECT_LE(split_excess, 0.f) << name << " theta_o=" << th << " angle=" << angle_deg << " (lambert + lobe split)";
        if (lambert > 0.f) ++with_lambert;
        if (bound < 0.5f * max_f_cos(*b, ctx, wo)) ++tighter;
      }
  EXPECT_GT(tighter, 20u);  // the microfacet and Phong lobes gain from it
  EXPECT_GT(with_lambert, 60u);  // diffuse, Phong, plastics and principled have a Lambertian part
}

TEST(BsdfBounds, HalfAngleLobeBoundHoldsAndFallsForMicrofacetLobes) {
  // g |cos| = f |cos| - lambert |cos| over the wi whose half vector is at least theta_h from the
  // normal (random directions, the sampler's, and a dense ring of half vectors at exactly
  // theta_h reflected into wi), against max_lobe_f_cos_half_angle.
  BSDFContext ctx;
  PCG32 rng(51, 52);
  auto all = glossy_bound_bsdfs();
  size_t tighter = 0;
  for (auto& [name, b] : all)
    for (float th : {0.f, 30.f, 60.f, 80.f})
      for (float half_deg : {0.f, 1.f, 3.f, 8.f, 20.f, 40.f}) {
        const float theta_h = half_deg * kPi / 180.f;
        const Vec3 wo = dir(th, 15.f);
        const float lambert = max_lambert_part(*b, ctx, wo), lobe = max_lobe_f_cos_half_angle(*b, ctx, wo, theta_h);
        float excess = 0;
        auto look = [&](const Vec3& wi) {
          if (!(length_squared(wi) > 0.f) || wi.z * wo.z <= 0.f) return;
          const Vec3 h = normalize(wo + wi);
          // (0.1% beyond theta_h: at the band's edge the cosine's float rounding is worth a few
          // 1e-4 of a steep lobe, which the Lightcuts bounds' widen_cos slack covers.)
          if (std::abs(h.z) > std::cos(theta_h * 1.001f)) return;
          const float fc = b->f(ctx, wo, wi).max_component() * std::abs(wi.z);
          excess = std::max(excess, fc - (lambert * std::abs(wi.z) + lobe) * 1.0001f - 1e-7f);
        };
        for (int i = 0; i < 20000; ++i) look((i & 1) ? random_dir(rng) : draw(*b, ctx, wo, rng).wi);
        for (int k = 0; k < 720; ++k) {
          const float phi = 2.f * kPi * float(k) / 720.f, a = theta_h * 1.002f;
          const Vec3 h(std::cos(phi) * std::sin(a), std::sin(phi) * std::sin(a), std::cos(a));
          look(2.f * dot(wo, h) * h - wo);
        }
        EXPECT_LE(excess, 0.f) << name << " theta_o=" << th << " theta_h=" << half_deg;
        // The bound falls with theta_h for the microfacet lobes (the default stays at the peak).
        if (half_deg == 20.f && lobe < 0.5f * max_lobe_f_cos_half_angle(*b, ctx, wo, 0.f)) ++tighter;
      }
  EXPECT_GE(tighter, 30u) << "microfacet lobes fall with the half vector's angle";
}

TEST(BsdfBounds, GrazingAndMaxFBoundsHoldAndTightenGlossyLobes) {
  // f |cos| over the wi with |cos wi| <= cos_max against max_f_cos_grazing, and f over all wi
  // against max_f, by random directions in that band, the sampler's, a dense ring at exactly
  // cos_max and one just above the horizon (where the microfacet f peaks).
  BSDFContext ctx;
  PCG32 rng(41, 42);
  auto all = glossy_bound_bsdfs();
  size_t tighter = 0;
  for (auto& [name, b] : all)
    for (float th : {0.f, 30.f, 60.f, 85.f}) {
      const Vec3 wo = dir(th, 15.f);
      const float fmax = max_f(*b, ctx, wo);
      EXPECT_TRUE(std::isfinite(fmax)) << name;
      float seen_f = 0;
      for (float cos_max : {0.5f, 0.2f, 0.05f, 0.01f}) {
        const float bound = max_f_cos_grazing(*b, ctx, wo, cos_max);
        float seen = 0;
        auto look = [&](const Vec3& wi) {
          if (!(length_squared(wi) > 0.f)) return;
          const float f = b->f(ctx, wo, wi).max_component();
          seen_f = std::max(seen_f, f);
          if (std::abs(wi.z) <= cos_max) seen = std::max(seen, f * std::abs(wi.z));
        };
        for (int i = 0; i < 20000; ++i) {
          if (i & 1) {
            const float z = cos_max * rng.next_float(), phi = 2.f * kPi * rng.next_float(), r = std::sqrt(1.f - z * z);
            look(Vec3(r * std::cos(phi), r * std::sin(phi), z));
          } else {
            look(draw(*b, ctx, wo, rng).wi);
          }
        }
        for (float z : {cos_max, 1e-3f})
          for (int k = 0; k < 720; ++k) {
            const float phi = 2.f * kPi * float(k) / 720.f, r = std::sqrt(1.f - z * z);
            look(Vec3(r * std::cos(phi), r * std::sin(phi), z));
          }
        EXPECT_LE(seen, bound * 1.0001f + 1e-7f) << name << " theta_o=" << th << " cos_max=" << cos_max;
        if (cos_max == 0.05f && bound < 0.2f * max_f_cos(*b, ctx, wo)) ++tighter;
      }
      EXPECT_LE(seen_f, fmax * 1.0001f) << name << " theta_o=" << th;
    }
  // Every BSDF but the Lambertian ones (and the coating whose f is Lambertian-like) falls to a
  // fifth of its bound or less toward the horizon; the default would never.
  EXPECT_GT(tighter, 30u);
  // The Dirac-only BSDFs have f = 0.
  EXPECT_EQ(max_f(*make_conductor(kGoldEta, kGoldK, C(1.f)), ctx, dir(30, 0)), 0.f);
}

TEST(BsdfBounds, MaxFCosIsExactForDiffuseAndPhong) {
  BSDFContext ctx;
  BSDFRef d = make_diffuse(C(0.3f, 0.8f, 0.5f));
  EXPECT_NEAR(max_f_cos(*d, ctx, dir(50, 0)), 0.8f / kPi, 1e-6f);
  // Phong: a dense search in the plane of incidence (where the maximum lies) meets the bound.
  for (float n : {1.f, 10.f, 100.f})
    for (float th : {0.f, 35.f, 70.f, 88.f}) {
      BSDFRef p = make_phong(C(0.4f), C(0.5f), n);
      Vec3 wo = dir(th, 0);
      float best = 0;
      for (int i = 0; i <= 200000; ++i) {
        float t = -90.f + 180.f * float(i) / 200000.f;  // signed polar angle in the x-z plane
        Vec3 wi = dir(std::abs(t), t < 0 ? 0.f : 180.f);
        best = std::max(best, p->f(ctx, wo, wi).max_component() * wi.z);
      }
      float bound = max_f_cos(*p, ctx, wo);
      EXPECT_GE(bound, best * 0.99999f) << "n=" << n << " th=" << th;
      EXPECT_NEAR(bound, best, 1e-3f * best) << "n=" << n << " th=" << th;
    }
}

TEST(BsdfBounds, AlbedoMatchesFurnaceAtNormalIncidence) {
  // albedo() is documented as approximate; it must be the furnace value for the exact models.
  BSDFContext ctx;
  std::vector<std::pair<std::string, BSDFRef>> exact = {
      {"diffuse", make_diffuse(C(0.6f))},
      {"phong", make_phong(C(0.3f), C(0.5f), 40.f)},
      {"plastic", make_plastic(1.5f, 1.f, C(0.5f), C(1.f), false)},
      {"conductor", make_conductor(kGoldEta, kGoldK, C(1.f))},
      {"thin dielectric", make_thin_dielectric(1.5f, 1.f, C(0.9f), C(0.7f))},
  };
  for (auto& [name, b] : exact) {
    Furnace f = furnace(*b, Vec3(0, 0, 1));
    EXPECT_NEAR(b->albedo(ctx).average(), f.mean, 4 * f.sigma + 3e-3) << name;
  }
  // The approximate ones stay within 10%.
  std::vector<std::pair<std::string, BSDFRef>> approx = {
      {"roughconductor", make_rough_conductor(MicrofacetType::GGX, 0.2f, 0.2f, kGoldEta, kGoldK, C(1.f))},
      {"roughplastic", make_rough_plastic(MicrofacetType::Beckmann, 0.2f, 1.5f, 1.f, C(0.5f), C(1.f), false)},
      {"principled", make_principled(C(0.5f), 0.2f, 0.3f, 0.5f)},
  };
  for (auto& [name, b] : approx) {
    Furnace f = furnace(*b, Vec3(0, 0, 1));
    EXPECT_NEAR(b->albedo(ctx).average(), f.mean, 0.1 * f.mean) << name;
  }
}

}  // namespace
}  // namespace ml
